#include "matcher/keypoints.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "common/error.hpp"
#include "common/kdtree.hpp"
#include "data/rings.hpp"

namespace sp {

std::vector<float> smoothness(const PointCloud& cloud, const KeypointConfig& cfg) {
  return smoothness(cloud, split_rings_by_azimuth(cloud), cfg);
}

std::vector<float> smoothness(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg) {
  require_split_of(rings, cloud, "key-points");
  const int N = int(cloud.size()), w = cfg.half_window;
  std::vector<float> c(cloud.size(), -1.f);
  if (N < 2 * w + 1) return c;
  // Structure of arrays, so that the window sums below vectorise across points (this stage was the largest
  // part of key-point selection). Each point's sums keep the order k - w .. k + w of the scalar form, so
  // the values are bit for bit the same.
  std::vector<float> x(cloud.size()), y(cloud.size()), z(cloud.size()), range(cloud.size());
  for (int k = 0; k < N; ++k) {
    x[std::size_t(k)] = cloud[std::size_t(k)].x, y[std::size_t(k)] = cloud[std::size_t(k)].y;
    z[std::size_t(k)] = cloud[std::size_t(k)].z;
    range[std::size_t(k)] = cloud[std::size_t(k)].xyz().norm();
  }
  const float min_r = float(cfg.min_range), max_r = float(cfg.max_range), gap = float(cfg.max_neighbour_gap);
  const float n = float(2 * w);
  std::vector<float> sx(cloud.size(), 0.f), sy(cloud.size(), 0.f), sz(cloud.size(), 0.f);
  std::vector<char> smooth_run(cloud.size(), 1);  // no neighbour across an occlusion border
  for (int o = -w; o <= w; ++o) {
    const float* __restrict xo = x.data() + o;
    const float* __restrict yo = y.data() + o;
    const float* __restrict zo = z.data() + o;
    const float* __restrict ro = range.data() + o;
    const float* __restrict r = range.data();
    float* __restrict ax = sx.data();
    float* __restrict ay = sy.data();
    float* __restrict az = sz.data();
    char* __restrict ok = smooth_run.data();
    for (int k = w; k < N - w; ++k) {
      ax[k] += xo[k], ay[k] += yo[k], az[k] += zo[k];  // includes p_k itself, removed below
      ok[k] &= char(std::abs(ro[k] - r[k]) <= gap * r[k]);
    }
  }
  for (int k = w; k < N - w; ++k) {
    const int ring = rings.ring_of_point[std::size_t(k)];
    // S: the w neighbours on each side within the same ring (rings are contiguous in a KITTI scan).
    if (rings.ring_of_point[std::size_t(k - w)] != ring || rings.ring_of_point[std::size_t(k + w)] != ring) continue;
    const float r = range[std::size_t(k)];
    if (!(r >= min_r && r <= max_r)) continue;  // also rejects NaN
    if (!smooth_run[std::size_t(k)]) continue;
    // Eq. 1: c = |sum_{k' in S} (p_k - p_k')| / (|S| |p_k|) = |2w p_k - sum_{k' in S} p_k'| / (2w |p_k|)
    const float ex = (n + 1) * x[std::size_t(k)] - sx[std::size_t(k)];
    const float ey = (n + 1) * y[std::size_t(k)] - sy[std::size_t(k)];
    const float ez = (n + 1) * z[std::size_t(k)] - sz[std::size_t(k)];
    c[std::size_t(k)] = std::sqrt(ex * ex + ey * ey + ez * ez) / (n * r);
  }
  return c;
}

namespace {

// Greedy non-maximum suppression in 3-D with a hash grid of cell size = radius.
class SpreadPicker {
 public:
  SpreadPicker(const PointCloud& cloud, std::vector<char>& taken) : cloud_(cloud), taken_(taken) {}

  void set_radius(float r) {
    radius_ = r;
    grid_.clear();
    if (r <= 0) return;
    for (int i : picked_) grid_[key(cell(cloud_[i].xyz()))].push_back(i);
  }

  // Walks `order` and picks points not taken and not within the radius of a pick, until `quota` picks.
  int pick(const std::vector<int>& order, int quota, std::vector<int>& out) {
    int got = 0;
    for (int i : order) {
      if (got >= quota) break;
      if (taken_[i] || !free_around(cloud_[i].xyz())) continue;
      taken_[i] = 1;
      picked_.push_back(i);
      out.push_back(i);
      if (radius_ > 0) grid_[key(cell(cloud_[i].xyz()))].push_back(i);
      ++got;
    }
    return got;
  }

 private:
  Eigen::Vector3i cell(const Eigen::Vector3f& p) const { return (p / radius_).array().floor().cast<int>(); }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    constexpr std::uint64_t kMask = (1u << 21) - 1;  // 21 bits an axis
    return (std::uint64_t(c.x()) & kMask) | ((std::uint64_t(c.y()) & kMask) << 21) |
           ((std::uint64_t(c.z()) & kMask) << 42);
  }
  bool free_around(const Eigen::Vector3f& p) const {
    if (radius_ <= 0) return true;
    const Eigen::Vector3i c = cell(p);
    const float r2 = radius_ * radius_;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == grid_.end()) continue;
          for (int j : it->second)
            if ((cloud_[j].xyz() - p).squaredNorm() < r2) return false;
        }
    return true;
  }

  const PointCloud& cloud_;
  std::vector<char>& taken_;
  std::vector<int> picked_;
  float radius_ = 0;
  std::unordered_map<std::uint64_t, std::vector<int>> grid_;
};

struct Candidates {
  std::vector<int> sharp, planar;  // by decreasing resp. increasing c
};

// The `count` usable indices with the largest c and the `count` with the smallest, each sorted. The two
// thresholds come from one array of the usable values: nth_element for the top, then again on the rest.
Candidates extreme_candidates(const std::vector<int>& usable, const std::vector<float>& c, std::size_t count) {
  Candidates out;
  const std::size_t N = usable.size();
  count = std::min(count, N);
  if (count == 0) return out;
  std::vector<float> values(N);
  for (std::size_t i = 0; i < N; ++i) values[i] = c[std::size_t(usable[i])];
  std::nth_element(values.begin(), values.begin() + long(N - count), values.end());
  const float sharp_limit = values[N - count];  // c >= this: among the `count` largest
  const std::size_t rest = std::max<std::size_t>(N - count, 1);
  const std::size_t low = std::min(count, rest) - 1;
  std::nth_element(values.begin(), values.begin() + long(low), values.begin() + long(rest));
  const float planar_limit = values[low];  // c <= this: among the `count` smallest
  out.sharp.reserve(count + 16);
  out.planar.reserve(count + 16);
  for (int k : usable) {
    const float v = c[std::size_t(k)];
    if (v >= sharp_limit) out.sharp.push_back(k);
    if (v <= planar_limit) out.planar.push_back(k);
  }
  std::sort(out.sharp.begin(), out.sharp.end(), [&](int a, int b) { return c[std::size_t(a)] > c[std::size_t(b)]; });
  std::sort(out.planar.begin(), out.planar.end(), [&](int a, int b) { return c[std::size_t(a)] < c[std::size_t(b)]; });
  out.sharp.resize(std::min(out.sharp.size(), count));  // ties at the limits
  out.planar.resize(std::min(out.planar.size(), count));
  return out;
}

}  // namespace

Keypoints select_smoothness_keypoints(const PointCloud& cloud, const KeypointConfig& cfg) {
  return select_smoothness_keypoints(cloud, split_rings_by_azimuth(cloud), cfg);
}

Keypoints select_smoothness_keypoints(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg,
                                      const std::vector<char>& eligible) {
  if (!eligible.empty() && eligible.size() != cloud.size())
    throw Error("select_smoothness_keypoints: " + std::to_string(eligible.size()) + " eligibility flags for " +
                std::to_string(cloud.size()) + " points");
  const std::vector<float> c = smoothness(cloud, rings, cfg);
  std::vector<int> usable;
  usable.reserve(cloud.size());
  for (int k = 0; k < int(c.size()); ++k)
    if (c[k] >= 0 && (eligible.empty() || eligible[std::size_t(k)])) usable.push_back(k);

  Keypoints kp;
  kp.usable_points = int(usable.size());
  const int n = std::min(cfg.count, int(usable.size()));
  const std::size_t pool = std::size_t(std::ceil(cfg.candidate_factor * cfg.count));
  const Candidates cand = extreme_candidates(usable, c, pool);
  const std::vector<int>& sharp = cand.sharp;
  const std::vector<int>& planar = cand.planar;

  std::vector<char> taken(cloud.size(), 0);
  SpreadPicker picker(cloud, taken);
  std::vector<int> sharp_picks, planar_picks;
  const int want_sharp = int(std::lround(cfg.sharp_fraction * n));
  // Rounds of shrinking suppression radius; the last round (radius 0) fills whatever is still missing, so
  // the count is exact whenever enough usable points exist. A side that runs dry hands its share over.
  for (int step = 0; step <= cfg.shrink_steps + 1; ++step) {
    const float r = step > cfg.shrink_steps ? 0.f : float(cfg.suppression_radius * std::pow(cfg.radius_shrink, step));
    picker.set_radius(r);
    picker.pick(sharp, want_sharp - int(sharp_picks.size()), sharp_picks);
    picker.pick(planar, n - want_sharp - int(planar_picks.size()), planar_picks);
    const int missing = n - int(sharp_picks.size() + planar_picks.size());
    if (missing > 0) picker.pick(sharp, missing, sharp_picks);
    const int still = n - int(sharp_picks.size() + planar_picks.size());
    if (still > 0) picker.pick(planar, still, planar_picks);
    if (int(sharp_picks.size() + planar_picks.size()) >= n) break;
  }

  kp.index = sharp_picks;
  kp.index.insert(kp.index.end(), planar_picks.begin(), planar_picks.end());
  kp.xyz.resize(3, long(kp.index.size()));
  kp.smoothness.resize(kp.index.size());
  kp.sharp.resize(kp.index.size());
  kp.c_max = sharp_picks.empty() ? 0.f : c[sharp_picks.front()];
  kp.c_min = planar_picks.empty() ? 0.f : c[planar_picks.front()];
  for (std::size_t i = 0; i < kp.index.size(); ++i) {
    const int k = kp.index[i];
    kp.xyz.col(long(i)) = cloud[k].xyz();
    kp.smoothness[i] = c[k];
    kp.sharp[i] = i < sharp_picks.size();
    if (kp.sharp[i]) kp.c_max = std::min(kp.c_max, c[k]);
    else kp.c_min = std::max(kp.c_min, c[k]);
  }
  return kp;
}

double keypoint_repeatability(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, const Pose& T_a_b,
                              double radius) {
  if (a.cols() == 0 || b.cols() == 0) return 0.0;
  const Eigen::Matrix3Xf b_in_a =
      ((T_a_b.linear().cast<float>() * b).colwise() + T_a_b.translation().cast<float>()).eval();
  KdTree tree;
  tree.build(b_in_a);
  int hits = 0;
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    std::size_t idx;
    float d2;
    tree.knn(a.col(i), 1, &idx, &d2);
    hits += d2 < radius * radius;
  }
  return double(hits) / double(a.cols());
}

}  // namespace sp
