#include "matcher/structure_keypoints.hpp"

#include "matcher/ground.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace sp {
namespace {

// The occupied cells of a dense grid, each given a slot (0, 1, ... in order of first touch) for compact
// per-cell arrays. The grid's index (one int a cell) is kept per thread and reset only where touched: a
// 0.2 m grid over +-40 m has 160k cells, and zeroing and faulting in dense arrays of them every scan cost
// more than the statistics themselves. A few indexes can be alive on one thread at once (the statistics'
// and the suppressions'); beyond those an index gets a private array.
class OccupiedCells {
 public:
  explicit OccupiedCells(std::size_t cells) : grid_cells_(cells) {
    for (Scratch& s : pool())
      if (!s.busy) {
        scratch_ = &s;
        break;
      }
    if (scratch_ == nullptr) {
      own_.assign(cells, -1);
      slot_ = &own_;
      return;
    }
    scratch_->busy = true;
    if (scratch_->slot.size() < cells) scratch_->slot.resize(cells, -1);
    slot_ = &scratch_->slot;
  }
  ~OccupiedCells() {
    if (scratch_ == nullptr) return;
    for (const int c : cells_) scratch_->slot[std::size_t(c)] = -1;
    scratch_->busy = false;
  }
  OccupiedCells(const OccupiedCells&) = delete;
  OccupiedCells& operator=(const OccupiedCells&) = delete;

  int find(int cell) const { return (*slot_)[std::size_t(cell)]; }  // -1: empty
  // The cell's slot, and whether it was new.
  std::pair<int, bool> insert(int cell) {
    int& s = (*slot_)[std::size_t(cell)];
    if (s >= 0) return {s, false};
    s = int(cells_.size());
    cells_.push_back(cell);
    return {s, true};
  }
  std::size_t size() const { return cells_.size(); }
  // The occupied cells in ascending cell order, as (cell, slot).
  std::vector<std::pair<int, int>> in_order() const {
    std::vector<std::pair<int, int>> out;
    out.reserve(cells_.size());
    for (std::size_t c = 0; c < grid_cells_; ++c)
      if ((*slot_)[c] >= 0) out.emplace_back(int(c), (*slot_)[c]);
    return out;
  }

 private:
  struct Scratch {
    std::vector<int> slot;
    bool busy = false;
  };
  static std::array<Scratch, 3>& pool() {
    thread_local std::array<Scratch, 3> p;
    return p;
  }
  Scratch* scratch_ = nullptr;
  std::vector<int> own_;
  std::vector<int>* slot_ = nullptr;
  std::size_t grid_cells_;  // the grid's cells (the shared index may be longer)
  std::vector<int> cells_;  // cell of each slot
};

// x-y positions on a grid of cell = radius: is a new one at least `radius` from all added so far?
class XySuppression {
 public:
  XySuppression(float radius, float extent)
      : grid_(std::max(radius, 1e-3f), extent + std::max(radius, 1e-3f)), r2_(radius * radius), index_(grid_.size()) {}
  bool free(const Eigen::Vector2f& p) const {
    const int ci = grid_.ix(p.x()), cj = grid_.ix(p.y());
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int i = ci + di, j = cj + dj;
        if (i < 0 || j < 0 || i >= grid_.n || j >= grid_.n) continue;
        const int s = index_.find(j * grid_.n + i);
        if (s < 0) continue;
        for (const Eigen::Vector2f& q : cells_[std::size_t(s)])
          if ((q - p).squaredNorm() < r2_) return false;
      }
    return true;
  }
  bool add(const Eigen::Vector2f& p) {  // false: outside the grid (not added)
    const int c = grid_.at(p.x(), p.y());
    if (c < 0) return false;
    const auto [s, fresh] = index_.insert(c);
    if (fresh) cells_.emplace_back();
    cells_[std::size_t(s)].push_back(p);
    return true;
  }

 private:
  Grid2 grid_;
  float r2_;
  OccupiedCells index_;
  std::vector<std::vector<Eigen::Vector2f>> cells_;  // a slot's positions
};

}  // namespace

StructureCentres structure_centres(const PointCloud& cloud, const KeypointConfig& cfg) {
  const StructureKeypointConfig& s = cfg.structure;
  StructureCentres out;
  const Grid2 ground_grid(float(s.ground_cell), float(cfg.max_range));
  GroundModel model;
  model.quadratic = s.quadratic_ground && !s.local_ground;
  model.grid_spacing = s.local_ground ? 0.f : float(s.ground_grid_spacing);
  model.grid_smoothing = float(s.ground_grid_smoothing);
  const GroundFit ground =
      fit_ground(cloud, ground_grid, float(s.ground_inlier), float(cfg.min_range), float(cfg.max_range), model);
  out.ground = ground.plane;
  const Eigen::Vector3f gp = out.ground;
  // The key-point's height reference (step 5): a crowned road, a crest or a verge tilts one plane differently
  // from scan to scan, and key-points at a fixed height above it carry that tilt. So by default a smooth
  // grid through the plane's cells (ground_grid_spacing), started from the quadratic through them
  // (quadratic_ground, else the plane); without the grid that surface itself; with local_ground the local ground
  // from the scan's ground heights (matcher/ground.hpp: 1 m cells' medians of the points near the plane,
  // their median offset from it within local_ground_reach cells).
  GroundHeights heights;
  if (s.local_ground)
    heights = ground_heights(cloud, gp, float(s.local_ground_cell), float(s.local_ground_band), float(cfg.max_range),
                             s.local_ground_min_points);
  auto reference_z = [&](float x, float y) {
    return s.local_ground ? heights.local_ground(x, y, gp, s.local_ground_reach) : ground.z(x, y);
  };

  // Column statistics of the off-ground points a fine cell (compact, a slot an occupied cell).
  const Grid2 g(float(s.cell), float(cfg.max_range));
  OccupiedCells cells(g.size());
  std::vector<int> count;
  std::vector<float> sx, sy, zlo, zhi;
  const float r0 = float(cfg.min_range * cfg.min_range), r1 = float(cfg.max_range * cfg.max_range);
  for (const auto& p : cloud) {
    const float r2 = p.x * p.x + p.y * p.y;
    if (!(r2 >= r0 && r2 <= r1) || !std::isfinite(p.z)) continue;
    if (p.z < plane_z(gp, p.x, p.y) + float(s.ground_clearance)) continue;
    const int c = g.at(p.x, p.y);
    if (c < 0) continue;
    const auto [slot, fresh] = cells.insert(c);
    if (fresh) count.push_back(0), sx.push_back(0), sy.push_back(0), zlo.push_back(p.z), zhi.push_back(p.z);
    const std::size_t k = std::size_t(slot);
    ++count[k], sx[k] += p.x, sy[k] += p.y;
    zlo[k] = std::min(zlo[k], p.z), zhi[k] = std::max(zhi[k], p.z);
  }
  // Tall columns: the 3 x 3 neighbourhood's z span (interior cells, in ascending cell order).
  std::vector<int> column;  // slots
  std::vector<char> is_column(cells.size(), 0);
  for (const auto& [c, k] : cells.in_order()) {
    const int i = c % g.n, j = c / g.n;
    if (i < 1 || j < 1 || i + 1 >= g.n || j + 1 >= g.n) continue;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int q = cells.find((j + dj) * g.n + i + di);
        if (q >= 0) lo = std::min(lo, zlo[std::size_t(q)]), hi = std::max(hi, zhi[std::size_t(q)]);
      }
    if (hi - lo > float(s.min_height_span)) column.push_back(k), is_column[std::size_t(k)] = 1;
  }
  std::vector<Eigen::Vector2f> centroid(cells.size());
  for (const int k : column) {
    const std::size_t q = std::size_t(k);
    centroid[q] = Eigen::Vector2f(sx[q] / float(count[q]), sy[q] / float(count[q]));
  }

  // Mean shift over the column cells' points (each cell as its centroid with its point count as weight).
  const float rad = float(s.shift_radius), rad2 = rad * rad;
  const int reach = int(std::ceil(rad / g.cell));
  struct Window {
    Eigen::Vector2f mean = Eigen::Vector2f::Zero();
    float weight = 0;
  };
  auto window = [&](const Eigen::Vector2f& at) {
    Window w;
    const int ci = g.ix(at.x()), cj = g.ix(at.y());
    for (int dj = -reach; dj <= reach; ++dj)
      for (int di = -reach; di <= reach; ++di) {
        const int i = ci + di, j = cj + dj;
        if (i < 0 || j < 0 || i >= g.n || j >= g.n) continue;
        const int slot = cells.find(j * g.n + i);
        if (slot < 0 || !is_column[std::size_t(slot)]) continue;
        const Eigen::Vector2f& c = centroid[std::size_t(slot)];
        if ((c - at).squaredNorm() > rad2) continue;
        const float wq = float(count[std::size_t(slot)]);
        w.mean += wq * c, w.weight += wq;
      }
    if (w.weight > 0) w.mean /= w.weight;
    return w;
  };
  struct Mode {
    Eigen::Vector2f xy;
    float support;
  };
  std::vector<Mode> modes;
  modes.reserve(column.size());
  for (int k : column) {
    Eigen::Vector2f m = centroid[std::size_t(k)];
    for (int it = 0; it < s.shift_steps; ++it) {
      const Window w = window(m);
      if (w.weight <= 0) break;
      const bool still = (w.mean - m).squaredNorm() < 1e-6f;
      m = w.mean;
      if (still) break;
    }
    const Window w = window(m);
    if (w.weight < float(s.min_support)) continue;
    modes.push_back({m, w.weight});
  }
  // One mode a structure, strongest first (greedy suppression on a grid of the suppression radius).
  std::stable_sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) { return a.support > b.support; });
  std::vector<Mode> kept;
  XySuppression nms(float(s.suppression), float(cfg.max_range));
  for (const Mode& md : modes)
    if (nms.free(md.xy) && nms.add(md.xy)) kept.push_back(md);
  // Spread over azimuth when there are more structures than key-points: a quota a sector first.
  std::vector<Mode> chosen;
  const std::size_t n = std::size_t(std::max(0, cfg.count));
  if (kept.size() > n) {
    const int sectors = std::max(1, s.azimuth_sectors);
    const std::size_t quota = n / std::size_t(sectors);
    std::vector<std::size_t> used(std::size_t(sectors), 0);
    std::vector<char> taken(kept.size(), 0);
    for (std::size_t i = 0; i < kept.size() && chosen.size() < n; ++i) {
      const float az = std::atan2(kept[i].xy.y(), kept[i].xy.x());
      const int sec = std::clamp(int((az + float(M_PI)) / (2 * float(M_PI)) * float(sectors)), 0, sectors - 1);
      if (used[std::size_t(sec)] < quota) ++used[std::size_t(sec)], taken[i] = 1, chosen.push_back(kept[i]);
    }
    for (std::size_t i = 0; i < kept.size() && chosen.size() < n; ++i)
      if (!taken[i]) chosen.push_back(kept[i]);
  } else {
    chosen = std::move(kept);
  }
  out.xyz.resize(3, long(chosen.size()));
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const Eigen::Vector2f& p = chosen[i].xy;
    out.xyz.col(long(i)) << p.x(), p.y(), reference_z(p.x(), p.y()) + float(s.height);
    out.support.push_back(chosen[i].support);
  }
  return out;
}

Keypoints select_structure_keypoints(const PointCloud& cloud, const KeypointConfig& cfg) {
  return select_structure_keypoints(cloud, split_rings_by_azimuth(cloud), cfg);
}

Keypoints select_structure_keypoints(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg) {
  const StructureCentres sc = structure_centres(cloud, cfg);
  Keypoints kp;
  const long ns = sc.xyz.cols();
  std::vector<Eigen::Vector3f> pts;
  for (long i = 0; i < ns; ++i) pts.push_back(sc.xyz.col(i));
  kp.index.assign(std::size_t(ns), -1);
  kp.smoothness.assign(std::size_t(ns), -1.f);
  kp.sharp.assign(std::size_t(ns), true);
  if (cfg.structure.fill_with_smoothness && ns < cfg.count) {
    // Some of the paper's picks fall near a centre and are skipped, so ns more are asked for. With
    // fill_off_ground the paper's selector picks among the points above plane + ground_clearance only.
    std::vector<char> eligible;
    if (cfg.structure.fill_off_ground) {
      eligible.resize(cloud.size());
      const float clearance = float(cfg.structure.ground_clearance);
      for (std::size_t k = 0; k < cloud.size(); ++k) {
        const auto& p = cloud[k];
        eligible[k] = p.z >= plane_z(sc.ground, p.x, p.y) + clearance;
      }
    }
    KeypointConfig more = cfg;
    more.count = cfg.count + int(ns);
    const Keypoints paper = select_smoothness_keypoints(cloud, rings, more, eligible);
    kp.usable_points = paper.usable_points;
    kp.c_min = paper.c_min, kp.c_max = paper.c_max;
    // Away from the structure centres in x-y: a pillar is an x-y neighbourhood (Eq. 2), two pillars on one
    // structure would describe the same points.
    XySuppression clear(float(cfg.structure.suppression), float(cfg.max_range) + 1.f);
    for (long i = 0; i < ns; ++i) clear.add(sc.xyz.col(i).head<2>());
    for (int k = 0; k < paper.size() && long(pts.size()) < cfg.count; ++k) {
      const Eigen::Vector3f p = paper.xyz.col(k);
      if (!clear.free(p.head<2>())) continue;
      pts.push_back(p);
      kp.index.push_back(paper.index[std::size_t(k)]);
      kp.smoothness.push_back(paper.smoothness[std::size_t(k)]);
      kp.sharp.push_back(paper.sharp[std::size_t(k)]);
    }
  }
  kp.xyz.resize(3, long(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) kp.xyz.col(long(i)) = pts[i];
  return kp;
}

}  // namespace sp
