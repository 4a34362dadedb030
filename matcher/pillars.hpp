#pragma once
// Pillars (paper Sec. 3.1, Eq. 2-3): for each key-point the up to z nearest scan points within d in the
// x-y plane (a grid on x, y), stacked as 11 features a point, zero padded to D = z * 11.
//
// Layout of one pillar column (what the training code must produce too): point omega (nearest first) at
// rows [omega * 11, omega * 11 + 11):
//   0-2  x, y, z                 3  intensity
//   4-6  offset to the pillar's centre of gravity (mean of its points)
//   7    |x|_2 (range of the point)
//   8-10 offset to the key-point
#include <Eigen/Core>

#include "common/point_cloud.hpp"
#include "matcher/matcher_config.hpp"

namespace sp {

inline constexpr int kPillarPointFeatures = 11;

// D x n, D = max_points * 11, one column a key-point's pillar. threads: OpenMP threads (0: default).
Eigen::MatrixXf pillar_features(const PointCloud& cloud, const Eigen::Matrix3Xf& keypoints, int max_points,
                                const PillarConfig& cfg, int threads = 0);

}  // namespace sp
