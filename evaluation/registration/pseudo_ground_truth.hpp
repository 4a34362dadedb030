#pragma once
// Pseudo ground truth for drives without GPS/IMU: chained odometry (GICP from a constant-velocity guess,
// or poses from any odometry, e.g. sp_odom's pipeline), optionally every consecutive pair refined directly
// by a precise registration (PCL GICP) from the chained guess, so that users can validate and fine-tune on
// their own sensor. Poses of LiDAR frame i in LiDAR frame 0.
#include <functional>
#include <string>
#include <vector>

#include "common/point_cloud.hpp"
#include "common/pose.hpp"
#include "evaluation/registration/registration_method.hpp"

namespace sp {

// GICP settings of a refinement from a guess already within centimetres: finer voxels (0.25 m keep twice the
// structure of 0.5 m) and correspondences up to 0.5 m.
inline BaselineConfig pair_refinement_config() {
  BaselineConfig c;
  c.voxel_size = 0.25;
  c.max_correspondence = 0.5;
  return c;
}

struct PseudoGroundTruthConfig {
  // Chaining: GICP from the constant-velocity guess (as KISS-ICP's odometry predicts), on 0.5 m voxels with
  // correspondences up to 2 m, which converges from a guess a frame of acceleration off (peers.md: GICP
  // from identity is < 5 cm on real KITTI pairs up to delta 5).
  BaselineConfig chain;
  // The pair refinement: each consecutive pair registered again from the chained pose. Off by default: it
  // adds a rotation bias a pair that the chain does not have, and on a creeping drive a voxel grid fixed to
  // the sensor pulls two scans a fraction of a voxel apart onto each other (measured against true poses:
  // docs/generalization.md, section 5).
  bool refine_pairs = false;
  BaselineConfig refine = pair_refinement_config();  // from the chained pair pose
  std::string method = "gicp";   // PCL method of the GICP chain and the refinement (registration_method.hpp)
  double max_refine_change = 0.3;  // m; a refinement moving the pair pose more than this is rejected (the
                                   // chained pose stays): from a good guess a precise method should not jump
  // The scans are registered with KITTI's elevation artefact undone (data/elevation_correction.hpp), as the
  // benchmarks' methods read them (RegistrationMethodsConfig::elevation_correction_deg).
  double elevation_correction_deg = kKittiElevationCorrectionDeg;

  template <class V>
  void visit(V& v) {
    v("elevation_correction_deg", elevation_correction_deg, {-kMaxElevationCorrectionDeg, kMaxElevationCorrectionDeg});
    v.section("chain", chain);
    v("refine_pairs", refine_pairs);
    v.section("refine", refine);
    v("method", method);
    v("max_refine_change", max_refine_change, {0, 100});
  }
};

struct PseudoGroundTruth {
  std::vector<Pose> poses;          // LiDAR frame i in frame 0
  std::vector<Pose> chained;        // after the chaining pass only
  int refined = 0, kept_chained = 0;  // pairs whose refinement was accepted / rejected (refine_pairs)
};

// scan(i) loads scan i of `frames` as stored (cfg.elevation_correction_deg is applied here). progress(i) is
// called after each registered pair (may be empty). With `chain` (LiDAR poses of the same frames from any odometry, e.g. sp_odom's pipeline), its consecutive steps
// replace the GICP chaining pass (refined as a chained GICP step would be, with refine_pairs).
PseudoGroundTruth pseudo_ground_truth(std::size_t frames, const std::function<PointCloud(std::size_t)>& scan,
                                      const PseudoGroundTruthConfig& cfg,
                                      const std::function<void(std::size_t)>& progress = {},
                                      const std::vector<Pose>* chain = nullptr);

}  // namespace sp
