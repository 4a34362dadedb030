#pragma once
// Training augmentation applied inside the C++ feature pipeline : point dropout and range
// jitter BEFORE key-point selection (they imitate a different laser sampling, so selection must see them),
// a rotation about the sensor AFTER it (the ring structure that selection walks depends on the azimuth
// origin, which a rotated cloud would move), then pillars on the rotated cloud.
#include <Eigen/Core>

#include "common/point_cloud.hpp"
#include "matcher/keypoints.hpp"
#include "matcher/matcher_config.hpp"

namespace sp {

struct Augmentation {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double dropout = 0;  // probability of dropping a point
  double jitter = 0;   // standard deviation of the noise added to each coordinate, m
  unsigned seed = 0;
};

struct AugmentedFeatures {
  Keypoints keypoints;      // xyz in the rotated frame
  Eigen::MatrixXf pillars;  // D x n
};

AugmentedFeatures augmented_features(PointCloud cloud, const Augmentation& aug, int points_per_pillar,
                                     const MatcherConfig& cfg);

}  // namespace sp
