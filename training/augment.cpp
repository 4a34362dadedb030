#include "training/augment.hpp"

#include <random>

#include "matcher/keypoint_selector.hpp"
#include "matcher/pillars.hpp"

namespace sp {

AugmentedFeatures augmented_features(PointCloud cloud, const Augmentation& aug, int points_per_pillar,
                                     const MatcherConfig& cfg) {
  if (aug.dropout > 0 || aug.jitter > 0) {
    std::mt19937 rng(aug.seed);
    std::bernoulli_distribution drop(aug.dropout);
    std::normal_distribution<float> noise(0.f, float(aug.jitter));
    PointCloud kept;
    kept.reserve(cloud.size());
    for (PointXYZI p : cloud) {  // the scan order (rings) is kept
      if (aug.dropout > 0 && drop(rng)) continue;
      if (aug.jitter > 0) p.x += noise(rng), p.y += noise(rng), p.z += noise(rng);
      kept.push_back(p);
    }
    cloud.swap(kept);
  }
  AugmentedFeatures f;
  f.keypoints = select_keypoints(cloud, cfg.keypoints);
  if (!aug.rotation.isIdentity()) {
    const Eigen::Matrix3f R = aug.rotation.cast<float>();
    for (PointXYZI& p : cloud) {
      const Eigen::Vector3f q = R * Eigen::Vector3f(p.x, p.y, p.z);
      p.x = q.x(), p.y = q.y(), p.z = q.z();
    }
    f.keypoints.xyz = R * f.keypoints.xyz;
  }
  f.pillars = pillar_features(cloud, f.keypoints.xyz, points_per_pillar, cfg.pillars, cfg.threads);
  return f;
}

}  // namespace sp
