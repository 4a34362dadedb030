#pragma once
// Key-point selection (paper Sec. 3.1, Eq. 1): the smoothness term c over each point's ring
// neighbourhood S, then the n points of the sharp (c > c_max) and planar (c < c_min) ends, with c_min and
// c_max found per scan so that the count is reached. Beyond the paper, a greedy non-maximum suppression
// spreads the picks over the scene (clusters of near-identical picks match nothing in the other frame).
#include <Eigen/Core>
#include <vector>

#include "common/point_cloud.hpp"
#include "common/pose.hpp"
#include "data/rings.hpp"
#include "matcher/matcher_config.hpp"

namespace sp {

struct Keypoints {
  std::vector<int> index;        // into the scan; -1: a constructed key-point (selector "structure")
  Eigen::Matrix3Xf xyz;          // one column a key-point
  std::vector<float> smoothness; // c of each key-point
  std::vector<bool> sharp;       // true: sharp end, false: planar end
  float c_min = 0, c_max = 0;    // the thresholds this scan needed (planar c <= c_min, sharp c >= c_max)
  int usable_points = 0;         // points with a valid c (that the selector was allowed to pick)
  int size() const { return int(index.size()); }
};

// c of every point (paper Eq. 1); negative where unusable (ring end, range limits, occlusion border). The
// overloads without `rings` split the scan into rings themselves (split_rings_by_azimuth); the odometry
// pipeline splits each scan once and hands the split to feature extraction and key-point selection alike.
std::vector<float> smoothness(const PointCloud& cloud, const KeypointConfig& cfg);
std::vector<float> smoothness(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg);

// The paper's selector (Eq. 1) whatever cfg.selector says: exactly cfg.count key-points when the scan has
// that many usable points, all usable ones otherwise; with `eligible` (one flag a point, empty: all) it picks
// among the flagged points only (the structure selector's fill off the ground). The selector by name
// (cfg.selector): matcher/keypoint_selector.hpp.
Keypoints select_smoothness_keypoints(const PointCloud& cloud, const KeypointConfig& cfg);
Keypoints select_smoothness_keypoints(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg,
                                      const std::vector<char>& eligible = {});

// Fraction of a's key-points with one of b's (mapped into a by T_a_b) within `radius`.
double keypoint_repeatability(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, const Pose& T_a_b,
                              double radius);

}  // namespace sp
