#pragma once
// Ground-truth correspondences between two key-point sets (paper Sec. 4, training): under the true motion
// T_a_b, key-points i of A and j of B are a match when each is the other's nearest neighbour and their
// distance is below match_distance; a key-point whose nearest neighbour on the other side is farther than
// unmatched_distance is unmatched (its ground truth is the dustbin); everything between is ignored (the
// sampling of the two scans differs, so a 0.2 m pair is neither clearly the same spot nor clearly not).
// Shared by training (through the Python module) and evaluation, so both label the same way.
#include <Eigen/Core>
#include <vector>

#include "common/config.hpp"
#include "common/pose.hpp"

namespace sp {

struct GroundTruthConfig {
  double match_distance = 0.1;      // m (paper)
  double unmatched_distance = 0.5;  // m (paper)

  template <class V>
  void visit(V& v) {
    v("match_distance", match_distance, {0, 100});
    v("unmatched_distance", unmatched_distance, {0, 100});
  }
};

struct GroundTruth {
  std::vector<Eigen::Vector2i> matches;  // (i in A, j in B)
  std::vector<int> unmatched_a, unmatched_b;
  int ignored_a = 0, ignored_b = 0;      // neither matched nor unmatched
};

// kp_a: 3 x n, kp_b: 3 x m; T_a_b maps B's points into A's frame. Throws sp::Error when
// unmatched_distance < match_distance.
GroundTruth label_ground_truth(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b,
                               const Pose& T_a_b, const GroundTruthConfig& cfg);

}  // namespace sp
