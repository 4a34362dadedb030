#pragma once
// The written reference of a simulated sequence as a GPS/IMU reference is: the exact camera trajectory
// seen through a calibration rotation between the LiDAR and the reference's frame, with the reference's
// own scale, and noise on every absolute pose (ReferenceConfig in sim_config.hpp; sizes in docs/realism.md).
#include <cstdint>

#include "common/pose.hpp"
#include "simulator/random.hpp"
#include "simulator/sim_config.hpp"

namespace sp {

class ReferenceErrors {
 public:
  // Draws the sequence's calibration rotation and scale from `seed`.
  ReferenceErrors(const ReferenceConfig& config, std::uint64_t seed);
  // The reference pose of the next frame from its exact camera pose (KITTI's convention: relative to frame
  // 0, the first call's reference is the identity). Call once a frame, in order.
  Pose next(const Pose& T_cam0_cami);

 private:
  ReferenceConfig cfg_;
  Rng rng_;
  Pose D_ = Pose::Identity();          // reference frame -> LiDAR-consistent camera frame
  double scale_ = 1.0;
  Eigen::Matrix<double, 6, 1> noise_;  // heading, tilts (rad), position (m): the autoregression's state
  bool first_ = true;
  Pose ref0_inv_ = Pose::Identity();
};

}  // namespace sp
