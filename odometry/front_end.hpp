#pragma once
// The odometry front-end interface: from the features of the current scan to the relative pose
// (q_last_curr, t_last_curr) that maps current points into the last frame. The A-LOAM frame-to-frame
// estimator ("loam") and a constant-velocity predictor ("cv", F-LOAM style) implement it; the StickyPillars
// matcher will be a third.
#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "common/pose.hpp"
#include "odometry/feature_extraction.hpp"

namespace sp {

enum class FrontEndStatus {
  tracked,               // matched against the last frame
  few_correspondences,   // matched, but with fewer correspondences than the configured minimum (a warning)
  initialising,          // no reference frame yet: the result is the motion prediction
};
const char* to_string(FrontEndStatus status);

struct FrontEndResult {
  Eigen::Quaterniond q_last_curr = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_last_curr = Eigen::Vector3d::Zero();
  FrontEndStatus status = FrontEndStatus::initialising;
  int edge_correspondences = 0, plane_correspondences = 0;

  Pose T_last_curr() const;
};

class FrontEnd {
 public:
  virtual ~FrontEnd() = default;
  virtual std::string name() const = 0;
  // Estimates the motion from the last scan given to estimate() to `curr`; `curr` becomes the last scan.
  virtual FrontEndResult estimate(const Features& curr) = 0;
  // The refined (mapping) motion of the scan just estimated; predictors that use it override this.
  virtual void observe_refined(const Pose& /*T_last_curr*/) {}
  // Drops the reference scan (e.g. after a degenerate scan); the motion prediction is kept.
  virtual void reset() = 0;
};

struct LaserOdometryConfig;

// "loam" (A-LOAM frame-to-frame) or "cv" (constant velocity); "stickypillars" and anything else throw
// sp::Error with a clear message.
std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg);

}  // namespace sp
