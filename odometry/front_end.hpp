#pragma once
// The odometry front-end interface: from the current scan and the motion model's prior to the relative
// pose (q_last_curr, t_last_curr) that maps current points into the last frame. The A-LOAM frame-to-frame
// estimator ("loam"), a constant-velocity predictor ("cv", F-LOAM style) and the StickyPillars matcher
// ("stickypillars", odometry/stickypillars_front_end.hpp) implement it; pipeline/front_end_factory.hpp
// builds them by name.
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

// One scan as every front-end sees it: the raw points (StickyPillars describes them itself), their A-LOAM
// features and, where the caller split it once for both (the pipeline), its rings.
struct Scan {
  const PointCloud& points;
  const Features& features;
  const RingSplit* rings = nullptr;  // nullptr: a front-end that needs the rings splits the scan itself
};

// The motion model's prediction of this scan's T_last_curr (pipeline/motion_model.hpp): the last refined
// motion, the identity until one was refined (known false).
struct MotionPrior {
  Pose T_last_curr = Pose::Identity();
  bool known = false;
};

struct FrontEndResult {
  Eigen::Quaterniond q_last_curr = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_last_curr = Eigen::Vector3d::Zero();
  FrontEndStatus status = FrontEndStatus::initialising;
  int edge_correspondences = 0, plane_correspondences = 0;
  int matches = 0, inliers = 0;      // StickyPillars: kept matches and RANSAC inliers
  bool fallback = false;             // the front-end's own estimate was refused; this is the fallback's
  // The front-end refused because the scans do not fix the motion along one direction (the matcher's
  // status ambiguous: a highway's guard rails): the prediction that stands in is as trusted as before.
  bool ambiguous = false;
  // Such a pair placed from the prediction instead (StickyPillarsFrontEndConfig::ambiguity_gap_m): tracked.
  bool placed_by_prior = false;
  std::string fallback_reason;
  // Motions (T_last_curr) the front-end found but refused (the matcher far from the prediction): with
  // the fallback's pose they are guesses for the map to decide among (pipeline/gating.hpp).
  std::vector<Pose> alternatives;

  Pose T_last_curr() const;
  // The result that reports the motion T_last_curr (status initialising; the caller sets it).
  static FrontEndResult from_motion(const Pose& T_last_curr);
};

class FrontEnd {
 public:
  virtual ~FrontEnd() = default;
  virtual std::string name() const = 0;
  // Estimates the motion from the last scan given to estimate() to `scan`, which becomes the last scan. The
  // prior is the motion model's: front-ends that predict or gate with it use it, the others ignore it.
  virtual FrontEndResult estimate(const Scan& scan, const MotionPrior& prior) = 0;
  // The work on the raw scan that needs neither features nor prior (StickyPillars: key-points and pillars),
  // which the pipeline runs beside feature extraction; estimate() of the same scan uses it.
  virtual void prepare(const PointCloud& /*points*/, const RingSplit& /*rings*/) {}
  // The work of estimate() that needs the features but not the prior (StickyPillars: the match; A-LOAM: its
  // whole step), which the pipeline runs ahead, beside the previous scan's mapping (frame pipelining); the
  // next estimate(), of the same scan, then only decides with the prior. Without it estimate() does it all.
  virtual void match(const Scan& /*scan*/) {}
  // Whether prepare() or match() read the scan's ring split (StickyPillars' key-points): without such a
  // front-end and with A-LOAM's vertical-angle rings the pipeline does not split the scan by azimuth.
  virtual bool reads_rings() const { return false; }
  // Drops the reference scan (e.g. after a degenerate scan).
  virtual void reset() = 0;
};

}  // namespace sp
