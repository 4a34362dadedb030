#include "odometry/feature_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/error.hpp"
#include "data/rings.hpp"
#include "odometry/voxel_filter.hpp"

namespace sp {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

int vertical_angle_ring(const PointXYZI& p, const VerticalAngleRings& r) {
  const double a = std::atan2(double(p.z), std::hypot(double(p.x), double(p.y))) * kRadToDeg;
  if (a > r.top_deg || a < r.bottom_deg) return -1;
  if (a >= r.block_split_deg) return int((r.top_deg - a) * r.upper_rings_per_deg + 0.5);
  return r.upper_rings + int((r.block_split_deg - a) * r.lower_rings_per_deg + 0.5);
}

enum class Label : unsigned char { none, sharp, less_sharp, flat };

// One ring of the scan during feature selection (section 1): its points in firing order and, for the
// usable range [begin, end), the curvature, label and "picked" flag of each point.
class RingSelector {
 public:
  RingSelector(const PointCloud& points, const FeatureConfig& cfg) : p_(points), cfg_(cfg) {
    const int n = int(p_.size());
    begin_ = cfg.curvature_half_window;
    end_ = n - cfg.curvature_half_window;
    curvature_.assign(p_.size(), 0.0);
    picked_.assign(p_.size(), false);
    label_.assign(p_.size(), Label::none);
  }

  // A ring with fewer usable points than sectors is skipped, as in A-LOAM.
  bool usable() const { return end_ - begin_ >= cfg_.sectors; }

  void select(Features& out) {
    compute_curvature();
    PointCloud less_flat;
    const int m = end_ - begin_;
    std::vector<int> order;
    for (int s = 0; s < cfg_.sectors; ++s) {
      const int sb = begin_ + m * s / cfg_.sectors, se = begin_ + m * (s + 1) / cfg_.sectors;
      order.resize(std::size_t(se - sb));
      std::iota(order.begin(), order.end(), sb);
      std::sort(order.begin(), order.end(), [&](int a, int b) { return curvature_[a] < curvature_[b]; });
      pick_sharp(order, out);
      pick_flat(order, out);
      // Less-flat: everything not labelled (less-)sharp, flat ones included.
      for (int k = sb; k < se; ++k)
        if (label_[k] != Label::sharp && label_[k] != Label::less_sharp) less_flat.push_back(p_[k]);
    }
    const PointCloud filtered = voxel_downsample(less_flat, cfg_.less_flat_leaf);
    out.less_flat.insert(out.less_flat.end(), filtered.begin(), filtered.end());
  }

 private:
  // c = |sum_{k' != k, |k'-k| <= w} (p_k' - p_k)|^2: squared norm, no normalisation (A-LOAM).
  void compute_curvature() {
    const int w = cfg_.curvature_half_window;
    for (int k = begin_; k < end_; ++k) {
      double dx = 0, dy = 0, dz = 0;
      for (int o = -w; o <= w; ++o) {
        dx += p_[k + o].x;
        dy += p_[k + o].y;
        dz += p_[k + o].z;
      }
      const double n = 2.0 * w + 1.0;  // the sum above includes p_k itself once
      dx -= n * p_[k].x;
      dy -= n * p_[k].y;
      dz -= n * p_[k].z;
      curvature_[k] = dx * dx + dy * dy + dz * dz;
    }
  }

  void pick_sharp(const std::vector<int>& order, Features& out) {
    int count = 0;
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      const int k = *it;
      if (picked_[k] || curvature_[k] <= cfg_.curvature_threshold) continue;
      ++count;
      if (count <= cfg_.sharp_per_sector) {
        label_[k] = Label::sharp;
        out.sharp.push_back(p_[k]);
        out.less_sharp.push_back(p_[k]);
      } else if (count <= cfg_.less_sharp_per_sector) {
        label_[k] = Label::less_sharp;
        out.less_sharp.push_back(p_[k]);
      } else {
        break;
      }
      suppress_neighbours(k);
    }
  }

  void pick_flat(const std::vector<int>& order, Features& out) {
    int count = 0;
    for (const int k : order) {
      if (count >= cfg_.flat_per_sector) break;
      if (picked_[k] || curvature_[k] >= cfg_.curvature_threshold) continue;
      label_[k] = Label::flat;
      out.flat.push_back(p_[k]);
      ++count;
      suppress_neighbours(k);
    }
  }

  // Marks the pick and up to w neighbours on each side, stopping at the first gap larger than the limit
  // (so that points across a depth jump stay available).
  void suppress_neighbours(int k) {
    picked_[k] = true;
    const int n = int(p_.size());
    for (int dir : {1, -1}) {
      for (int l = 1; l <= cfg_.suppression_half_window; ++l) {
        const int i = k + dir * l, prev = i - dir;
        if (i < 0 || i >= n) break;
        const double dx = p_[i].x - p_[prev].x, dy = p_[i].y - p_[prev].y, dz = p_[i].z - p_[prev].z;
        if (dx * dx + dy * dy + dz * dz > cfg_.suppression_gap_sq) break;
        picked_[i] = true;
      }
    }
  }

  const PointCloud& p_;
  const FeatureConfig& cfg_;
  int begin_ = 0, end_ = 0;
  std::vector<double> curvature_;
  std::vector<bool> picked_;
  std::vector<Label> label_;
};

}  // namespace

void validate(const FeatureConfig& cfg) {
  if (cfg.ring_method != "azimuth" && cfg.ring_method != "vertical_angle")
    throw Error("features: unknown ring_method '" + cfg.ring_method + "' (expected azimuth or vertical_angle)");
  if (!(cfg.maximum_range > cfg.minimum_range))
    throw Error("features: maximum_range " + std::to_string(cfg.maximum_range) + " m must exceed minimum_range " +
                std::to_string(cfg.minimum_range) + " m");
}

std::vector<int> assign_rings(const PointCloud& cloud, const FeatureConfig& cfg) {
  validate(cfg);
  if (cfg.ring_method == "azimuth") return split_rings_by_azimuth(cloud).ring_of_point;
  std::vector<int> rings(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) rings[i] = vertical_angle_ring(cloud[i], cfg.vertical_angle);
  return rings;
}

Features extract_features(const PointCloud& cloud, const FeatureConfig& cfg) {
  return extract_features(cloud, cfg.ring_method == "azimuth" ? split_rings_by_azimuth(cloud) : RingSplit{}, cfg);
}

Features extract_features(const PointCloud& cloud, const RingSplit& split, const FeatureConfig& cfg,
                          WorkShare* share) {
  validate(cfg);
  const bool azimuth = cfg.ring_method == "azimuth";
  if (azimuth) require_split_of(split, cloud, "features");
  Features out;
  out.input_points = cloud.size();
  const std::vector<int> own = azimuth ? std::vector<int>{} : assign_rings(cloud, cfg);
  const std::vector<int>& ring_of_point = azimuth ? split.ring_of_point : own;  // the split itself, not a copy

  // Range and ring filters, then the points grouped by ring in firing order; intensity := ring (A-LOAM).
  std::vector<PointCloud> rings(std::size_t(cfg.max_ring) + 1);
  const double min_range_sq = cfg.minimum_range * cfg.minimum_range;
  const double max_range_sq = cfg.maximum_range * cfg.maximum_range;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointXYZI& p = cloud[i];
    const int ring = ring_of_point[i];
    if (ring < 0 || ring > cfg.max_ring) continue;
    const double range_sq = double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z;
    if (range_sq < min_range_sq || range_sq > max_range_sq) continue;
    rings[std::size_t(ring)].push_back({p.x, p.y, p.z, float(ring)});
    ++out.used_points;
  }
  // Each ring selects on its own (section 1); the clouds are then joined in ring order, as A-LOAM's are.
  std::vector<Features> by_ring(rings.size());
  const auto select_ring = [&](int r) {
    RingSelector selector(rings[std::size_t(r)], cfg);
    if (selector.usable()) selector.select(by_ring[std::size_t(r)]);
  };
  if (share != nullptr) share->run(int(rings.size()), select_ring);
  else for (int r = 0; r < int(rings.size()); ++r) select_ring(r);
  const auto join = [&](PointCloud Features::*cloud_of) {
    std::size_t n = 0;
    for (const Features& f : by_ring) n += (f.*cloud_of).size();
    PointCloud& joined = out.*cloud_of;
    joined.reserve(n);
    for (const Features& f : by_ring) joined.insert(joined.end(), (f.*cloud_of).begin(), (f.*cloud_of).end());
  };
  for (PointCloud Features::*cloud_of : {&Features::sharp, &Features::less_sharp, &Features::flat, &Features::less_flat})
    join(cloud_of);
  return out;
}

}  // namespace sp
