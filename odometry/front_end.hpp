#pragma once
// The odometry front-end interface: from the features of the current scan to the relative pose
// (q_last_curr, t_last_curr) that maps current points into the last frame. The A-LOAM frame-to-frame
// estimator ("loam"), a constant-velocity predictor ("cv", F-LOAM style) and the StickyPillars matcher
// ("stickypillars", odometry/stickypillars_front_end.hpp) implement it.
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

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
  int matches = 0, inliers = 0;      // StickyPillars: kept matches and RANSAC inliers
  bool fallback = false;             // the front-end's own estimate was refused; this is the fallback's
  std::string fallback_reason;
  // Motions (T_last_curr) the front-end found but refused (the matcher far from the prediction): with
  // the fallback's pose they are guesses for the map to decide among (mapping/hypotheses.hpp).
  std::vector<Pose> alternatives;

  Pose T_last_curr() const;
};

class FrontEnd {
 public:
  virtual ~FrontEnd() = default;
  virtual std::string name() const = 0;
  // Estimates the motion from the last scan given to estimate() to `curr`; `curr` becomes the last scan.
  virtual FrontEndResult estimate(const Features& curr) = 0;
  // The same with the raw scan, for front-ends that describe it themselves (StickyPillars).
  virtual FrontEndResult estimate(const PointCloud& /*cloud*/, const Features& curr) { return estimate(curr); }
  // The refined (mapping) motion of the scan just estimated; predictors that use it override this.
  virtual void observe_refined(const Pose& /*T_last_curr*/) {}
  // Drops the reference scan (e.g. after a degenerate scan); the motion prediction is kept.
  virtual void reset() = 0;
};

struct LaserOdometryConfig;
struct StickyPillarsFrontEndConfig;

// "loam" (A-LOAM frame-to-frame), "cv" (constant velocity) or "stickypillars"; anything else, or
// StickyPillars without usable weights, throws sp::Error with a clear message.
std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg,
                                         const StickyPillarsFrontEndConfig& sp_cfg);
std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg);

}  // namespace sp
