#include "mapping/cube_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

#include "common/error.hpp"
#include "odometry/voxel_filter.hpp"

namespace sp {

CubeMap::CubeMap(const CubeGridConfig& cfg)
    : cfg_(cfg), keep_first_(cfg.voxel_update == "first"), centre_(cfg.initial_centre) {
  if (!keep_first_ && cfg_.voxel_update != "centroid")
    throw Error("mapping: grid.voxel_update '" + cfg_.voxel_update + "' is not first or centroid");
  for (int a = 0; a < 3; ++a) {
    if (centre_[a] < 0 || centre_[a] >= cfg_.dims[a]) throw Error("mapping: grid centre outside the grid");
    if (2 * cfg_.shift_margin >= cfg_.dims[a]) throw Error("mapping: shift margin too large for the grid");
  }
  cubes_.resize(std::size_t(cfg_.dims[0]) * std::size_t(cfg_.dims[1]) * std::size_t(cfg_.dims[2]));
}

// World cube floor((x + size/2) / size), offset by the centre (A-LOAM's int() with its negative fix-up).
std::array<int, 3> CubeMap::grid_index(const Eigen::Vector3d& p) const {
  std::array<int, 3> g;
  for (int a = 0; a < 3; ++a)
    g[a] = int(std::floor((p[a] + 0.5 * cfg_.cube_size) / cfg_.cube_size)) + centre_[a];
  return g;
}

bool CubeMap::inside(const std::array<int, 3>& g) const {
  for (int a = 0; a < 3; ++a)
    if (g[a] < 0 || g[a] >= cfg_.dims[a]) return false;
  return true;
}

std::size_t CubeMap::flat(const std::array<int, 3>& g) const {
  return std::size_t(g[0]) + std::size_t(cfg_.dims[0]) * (std::size_t(g[1]) + std::size_t(cfg_.dims[1]) * std::size_t(g[2]));
}

// Moves every cube one step along `axis` (direction +1: towards higher indices); the slice pushed out is
// dropped and the one opened is empty.
void CubeMap::shift(int axis, int direction) {
  std::vector<Cube> moved(cubes_.size());
  std::array<int, 3> g;
  for (g[2] = 0; g[2] < cfg_.dims[2]; ++g[2])
    for (g[1] = 0; g[1] < cfg_.dims[1]; ++g[1])
      for (g[0] = 0; g[0] < cfg_.dims[0]; ++g[0]) {
        std::array<int, 3> src = g;
        src[axis] -= direction;
        if (inside(src)) moved[flat(g)] = std::move(cubes_[flat(src)]);
      }
  cubes_ = std::move(moved);
  points_ = edge_points() + plane_points();  // the slice pushed out is gone
  centre_[axis] += direction;
  ++shifts_;
}

void CubeMap::recentre(const Eigen::Vector3d& sensor_position) {
  for (int a = 0; a < 3; ++a) {
    while (grid_index(sensor_position)[a] < cfg_.shift_margin) shift(a, +1);
    while (grid_index(sensor_position)[a] >= cfg_.dims[a] - cfg_.shift_margin) shift(a, -1);
  }
}

void CubeMap::gather(const Eigen::Vector3d& sensor_position, PointCloud& edges, PointCloud& planes) const {
  edges.clear();
  planes.clear();
  const std::array<int, 3> c = grid_index(sensor_position);
  std::array<int, 3> g;
  for (g[2] = c[2] - cfg_.search_half[2]; g[2] <= c[2] + cfg_.search_half[2]; ++g[2])
    for (g[1] = c[1] - cfg_.search_half[1]; g[1] <= c[1] + cfg_.search_half[1]; ++g[1])
      for (g[0] = c[0] - cfg_.search_half[0]; g[0] <= c[0] + cfg_.search_half[0]; ++g[0]) {
        if (!inside(g)) continue;
        const Cube& cube = cubes_[flat(g)];
        edges.insert(edges.end(), cube.edges.begin(), cube.edges.end());
        planes.insert(planes.end(), cube.planes.begin(), cube.planes.end());
      }
}

void CubeMap::insert(const PointCloud& edges, const PointCloud& planes, double edge_leaf, double plane_leaf,
                     const Eigen::Vector3d& sensor_position) {
  if (keep_first_) {
    if (viewpoints_.size() >= std::size_t(kNoView)) throw Error("mapping: more inserts than viewpoint indices");
    const auto view = std::uint32_t(viewpoints_.size());
    viewpoints_.push_back(sensor_position.cast<float>());
    auto add = [&](const PointCloud& cloud, double leaf, PointCloud Cube::*points,
                   std::unordered_set<std::uint64_t> Cube::*voxels, Cells Cube::*cells) {
      const double inv_leaf = leaf > 0 ? 1.0 / leaf : 0.0;
      for (const PointXYZI& p : cloud) {
        const std::array<int, 3> g = grid_index(p.xyzd());
        if (!inside(g)) continue;
        Cube& cube = cubes_[flat(g)];
        if (leaf > 0 && !(cube.*voxels).insert(voxel_key(p, inv_leaf)).second) continue;
        (cube.*points).push_back(p);
        add_to_cells(p.xyz(), cube.*cells, view);
        ++points_;
      }
    };
    add(edges, edge_leaf, &Cube::edges, &Cube::edge_voxels, &Cube::edge_cells);
    add(planes, plane_leaf, &Cube::planes, &Cube::plane_voxels, &Cube::plane_cells);
  } else {
    std::vector<bool> touched(cubes_.size(), false);
    auto add = [&](const PointCloud& cloud, PointCloud Cube::*member) {
      for (const PointXYZI& p : cloud) {
        const std::array<int, 3> g = grid_index(p.xyzd());
        if (!inside(g)) continue;
        const std::size_t i = flat(g);
        (cubes_[i].*member).push_back(p);
        ++points_;
        touched[i] = true;
      }
    };
    add(edges, &Cube::edges);
    add(planes, &Cube::planes);
    // A-LOAM re-filters the cubes around the sensor after each insertion; the cubes that received points
    // are the ones that can have changed.
    for (std::size_t i = 0; i < cubes_.size(); ++i) {
      if (!touched[i]) continue;
      points_ -= cubes_[i].edges.size() + cubes_[i].planes.size();
      cubes_[i].edges = voxel_downsample(cubes_[i].edges, edge_leaf);
      cubes_[i].planes = voxel_downsample(cubes_[i].planes, plane_leaf);
      points_ += cubes_[i].edges.size() + cubes_[i].planes.size();
      index(cubes_[i]);
    }
  }
  if (cfg_.max_points > 0 && points_ > std::size_t(cfg_.max_points)) evict_farthest(sensor_position);
}

// Empties whole cubes, farthest from the sensor's cube first (squared grid distance), until the map holds
// at most max_points; cubes of the matching neighbourhood stay even if they alone exceed the bound.
void CubeMap::evict_farthest(const Eigen::Vector3d& sensor_position) {
  const std::array<int, 3> c = grid_index(sensor_position);
  std::vector<std::pair<long, std::size_t>> candidates;  // (squared distance, cube)
  std::array<int, 3> g;
  for (g[2] = 0; g[2] < cfg_.dims[2]; ++g[2])
    for (g[1] = 0; g[1] < cfg_.dims[1]; ++g[1])
      for (g[0] = 0; g[0] < cfg_.dims[0]; ++g[0]) {
        const Cube& cube = cubes_[flat(g)];
        if (cube.edges.empty() && cube.planes.empty()) continue;
        long d2 = 0;
        bool in_neighbourhood = true;
        for (int a = 0; a < 3; ++a) {
          const long d = g[a] - c[a];
          d2 += d * d;
          in_neighbourhood = in_neighbourhood && std::labs(d) <= cfg_.search_half[a];
        }
        if (!in_neighbourhood) candidates.push_back({d2, flat(g)});
      }
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [d2, i] : candidates) {
    if (points_ <= std::size_t(cfg_.max_points)) break;
    points_ -= cubes_[i].edges.size() + cubes_[i].planes.size();
    cubes_[i] = Cube{};  // releases the memory (clear() would keep the capacity)
    ++evicted_;
  }
}

// Map points lie inside the grid; a query far outside it saturates at the key range (voxel_of).
Eigen::Vector3i CubeMap::cell_of(const Eigen::Vector3f& p) const { return voxel_of(p, 1.0 / cfg_.cell_size); }

void CubeMap::add_to_cells(const Eigen::Vector3f& p, Cells& cells, std::uint32_t view) const {
  cells[voxel_key(cell_of(p))].push_back(p, view);
}

bool CubeMap::viewpoint(std::uint32_t view, Eigen::Vector3d& sensor_position) const {
  if (view >= viewpoints_.size()) return false;
  sensor_position = viewpoints_[view].cast<double>();
  return true;
}

void CubeMap::index(Cube& cube) const {
  cube.edge_cells.clear();
  cube.plane_cells.clear();
  for (const PointXYZI& p : cube.edges) add_to_cells(p.xyz(), cube.edge_cells);
  for (const PointXYZI& p : cube.planes) add_to_cells(p.xyz(), cube.plane_cells);
}

std::array<std::size_t, 2> CubeMap::select(const Eigen::Vector3d& sensor_position) {
  selected_ = grid_index(sensor_position);
  std::array<std::size_t, 2> n{0, 0};
  std::array<int, 3> g;
  for (g[2] = selected_[2] - cfg_.search_half[2]; g[2] <= selected_[2] + cfg_.search_half[2]; ++g[2])
    for (g[1] = selected_[1] - cfg_.search_half[1]; g[1] <= selected_[1] + cfg_.search_half[1]; ++g[1])
      for (g[0] = selected_[0] - cfg_.search_half[0]; g[0] <= selected_[0] + cfg_.search_half[0]; ++g[0]) {
        if (!inside(g)) continue;
        n[0] += cubes_[flat(g)].edges.size();
        n[1] += cubes_[flat(g)].planes.size();
      }
  return n;
}

// The cells that the query's bounding box q +- r overlaps, nearest first, in each cube of the selected
// neighbourhood that the box overlaps; the k best kept by insertion into a short sorted list. Once k points
// are found, a cell whose box is no nearer than the k-th point cannot improve the list and the search ends:
// the same k points as visiting every cell (up to the order of equal distances), with fewer distances
// (A-LOAM's fine radius against 2 m cells: 3.7 cells and 41 points a query on simulated 21).
std::size_t CubeMap::knn_within(Layer layer, const Eigen::Vector3f& q, std::size_t k, double max_squared_distance,
                                Eigen::Vector3f* points, float* squared_distances, std::uint32_t* views) const {
  k = std::min(k, kMaxK);
  if (k == 0 || !(max_squared_distance > 0)) return 0;
  // As KdTree::knn_within: d < bound in floats exactly when d < the double bound.
  float max_d2 = float(max_squared_distance);
  if (double(max_d2) < max_squared_distance) max_d2 = std::nextafter(max_d2, std::numeric_limits<float>::infinity());
  const float r = float(std::sqrt(max_squared_distance));
  const Eigen::Vector3f lo = q.array() - r, hi = q.array() + r;
  const std::array<int, 3> g_lo = grid_index(lo.cast<double>()), g_hi = grid_index(hi.cast<double>());
  std::array<int, 3> cube_lo, cube_hi;
  for (int a = 0; a < 3; ++a) {
    cube_lo[a] = std::max({g_lo[a], selected_[a] - cfg_.search_half[a], 0});
    cube_hi[a] = std::min({g_hi[a], selected_[a] + cfg_.search_half[a], cfg_.dims[a] - 1});
    if (cube_lo[a] > cube_hi[a]) return 0;
  }
  // The overlapped cells with the squared distance from q to each one's box, visited nearest first. A wide
  // radius (the basin's) overlaps more cells than the list holds: it goes ring by ring instead.
  struct Cell {
    float d2;
    std::uint64_t key;
  };
  constexpr int kSortedCells = 27;
  Cell cells_by_distance[kSortedCells];
  const Eigen::Vector3i c_lo = cell_of(lo), c_hi = cell_of(hi);
  const Eigen::Vector3i span = c_hi - c_lo + Eigen::Vector3i::Ones();
  const bool sorted = span.prod() <= kSortedCells;
  const float side = float(cfg_.cell_size);
  constexpr float kGuard = 1e-3f;  // m
  int n_cells = 0;
  std::size_t found = 0;
  float bound = max_d2;  // a point enters the list when nearer: max_d2 until k are found, then the k-th's
  auto scan = [&](std::uint64_t key) {
    std::array<int, 3> g;
    for (g[2] = cube_lo[2]; g[2] <= cube_hi[2]; ++g[2])
      for (g[1] = cube_lo[1]; g[1] <= cube_hi[1]; ++g[1])
        for (g[0] = cube_lo[0]; g[0] <= cube_hi[0]; ++g[0]) {
          const Cube& cube = cubes_[flat(g)];
          const Cells& cells = layer == Layer::edges ? cube.edge_cells : cube.plane_cells;
          const CellPoints* found_cell = cells.find(key);
          if (found_cell == nullptr) continue;
          const CellPoints& cp = *found_cell;
          // Distances a block at a time (a loop the compiler vectorises), then the few that enter the list.
          constexpr std::size_t kBlock = 64;
          float d2s[kBlock];
          for (std::size_t i0 = 0; i0 < cp.size(); i0 += kBlock) {
            const std::size_t nb = std::min(kBlock, cp.size() - i0);
            const float *x = cp.x.data() + i0, *y = cp.y.data() + i0, *z = cp.z.data() + i0;
            for (std::size_t i = 0; i < nb; ++i) {
              const float dx = x[i] - q.x(), dy = y[i] - q.y(), dz = z[i] - q.z();
              d2s[i] = dx * dx + dy * dy + dz * dz;  // the order of (p - q).squaredNorm()
            }
            for (std::size_t i = 0; i < nb; ++i) {
              const float d2 = d2s[i];
              if (!(d2 < bound)) continue;
              std::size_t j = found < k ? found++ : k - 1;
              for (; j > 0 && squared_distances[j - 1] > d2; --j) {
                squared_distances[j] = squared_distances[j - 1];
                points[j] = points[j - 1];
                if (views) views[j] = views[j - 1];
              }
              squared_distances[j] = d2;
              points[j] = Eigen::Vector3f(x[i], y[i], z[i]);
              if (views) views[j] = cp.view[i0 + i];
              if (found == k) bound = std::min(max_d2, squared_distances[k - 1]);
            }
          }
        }
  };
  // The box a little larger than the cell (kGuard) so that float rounding never puts one of its points
  // nearer than the box.
  const auto box_d2 = [&](const Eigen::Vector3i& c) {
    float d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const float below = float(c[a]) * side - q[a], above = q[a] - float(c[a] + 1) * side;
      const float d = std::max({below - kGuard, above - kGuard, 0.0f});
      d2 += d * d;
    }
    return d2;
  };
  Eigen::Vector3i c;
  if (!sorted) {
    // A wide radius: the overlapped cells ring by ring around q's cell (Chebyshev distance R in cells), each
    // cell visited when its box is nearer than the bound. Every cell of ring R is at least (R - 1) cells
    // away, so once that is no nearer than the bound the rest cannot improve the list.
    const Eigen::Vector3i c0 = cell_of(q);
    const int rings = (c_hi - c0).cwiseMax(c0 - c_lo).maxCoeff();
    for (int R = 0; R <= rings; ++R) {
      const float reach = float(R - 1) * side - kGuard;
      if (R > 1 && reach * reach >= bound) break;
      const Eigen::Vector3i lo_r = c_lo.cwiseMax(c0 - Eigen::Vector3i::Constant(R));
      const Eigen::Vector3i hi_r = c_hi.cwiseMin(c0 + Eigen::Vector3i::Constant(R));
      for (c.z() = lo_r.z(); c.z() <= hi_r.z(); ++c.z())
        for (c.y() = lo_r.y(); c.y() <= hi_r.y(); ++c.y())
          for (c.x() = lo_r.x(); c.x() <= hi_r.x(); ++c.x())
            if ((c - c0).cwiseAbs().maxCoeff() == R && box_d2(c) < bound) scan(voxel_key(c));
    }
    return found;
  }
  for (c.z() = c_lo.z(); c.z() <= c_hi.z(); ++c.z())
    for (c.y() = c_lo.y(); c.y() <= c_hi.y(); ++c.y())
      for (c.x() = c_lo.x(); c.x() <= c_hi.x(); ++c.x()) {
        const float d2 = box_d2(c);
        int j = n_cells++;
        for (; j > 0 && cells_by_distance[j - 1].d2 > d2; --j) cells_by_distance[j] = cells_by_distance[j - 1];
        cells_by_distance[j] = {d2, voxel_key(c)};
      }
  for (int i = 0; i < n_cells; ++i) {
    const float d2 = cells_by_distance[i].d2;
    if (d2 >= max_d2 || (found == k && d2 >= squared_distances[k - 1])) break;
    scan(cells_by_distance[i].key);
  }
  return found;
}

std::size_t CubeMap::edge_points() const {
  std::size_t n = 0;
  for (const Cube& c : cubes_) n += c.edges.size();
  return n;
}

std::size_t CubeMap::plane_points() const {
  std::size_t n = 0;
  for (const Cube& c : cubes_) n += c.planes.size();
  return n;
}

}  // namespace sp
