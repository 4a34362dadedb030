#pragma once
// The odometry front-end interface: from the current scan to the measured relative pose (q_last_curr,
// t_last_curr) that maps current points into the last frame. The A-LOAM frame-to-frame
// estimator ("loam"), a constant-velocity predictor ("cv", F-LOAM style) and the StickyPillars matcher
// ("stickypillars", odometry/stickypillars_front_end.hpp) implement it; odometry/front_end_factory.hpp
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
  initialising,          // no reference frame yet: no motion measured
  // The scans do not fix the motion along one direction (the matcher's status ambiguous: a highway's guard
  // rails); refit_near() may still place the pair from the prediction.
  ambiguous,
  refused,               // no motion found (too few inliers, a degenerate spread)
  predicted,             // the front-end measures nothing: its motion is the prediction (constant velocity)
};
const char* to_string(FrontEndStatus status);
// Whether the status carries a measured motion (tracked, few_correspondences).
bool measured(FrontEndStatus status);

// One scan as every front-end sees it: the raw points (StickyPillars describes them itself), their A-LOAM
// features and, where the caller split it once for both (the pipeline), its rings.
struct Scan {
  const PointCloud& points;
  const Features& features;
  const RingSplit* rings = nullptr;  // nullptr: a front-end that needs the rings splits the scan itself
};

// What a front-end measured: the motion T_last_curr that maps the current scan into the last one, how it
// found it, and other motions it found beside (its fallback step's). Front-ends measure; the motion gate
// (pipeline/motion_gate.hpp) compares the measurement with the prediction and decides.
struct FrontEndResult {
  Eigen::Quaterniond q_last_curr = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_last_curr = Eigen::Vector3d::Zero();
  FrontEndStatus status = FrontEndStatus::initialising;
  int edge_correspondences = 0, plane_correspondences = 0;
  int matches = 0, inliers = 0;  // StickyPillars: kept matches and RANSAC inliers (its support)
  std::string reason;            // why ambiguous or refused (the matcher's status)
  // Motions beside the measured one (StickyPillars with fallback loam: the A-LOAM step's), offered to the
  // map when the gate widens the frame.
  std::vector<Pose> alternatives;

  Pose T_last_curr() const;
  // The result that reports the motion T_last_curr (status initialising; the caller sets it).
  static FrontEndResult from_motion(const Pose& T_last_curr);
};

class FrontEnd {
 public:
  virtual ~FrontEnd() = default;
  virtual std::string name() const = 0;
  // Measures the motion from the last scan given to estimate() to `scan`, which becomes the last scan.
  virtual FrontEndResult estimate(const Scan& scan) = 0;
  // The last pair's motion refitted from T_last_curr (the gate's prediction): for a pair found ambiguous the
  // prediction picks the branch while the scans place it (StickyPillarsMatcher::refine_near); a step that
  // starts from its own last estimate (A-LOAM's) starts from the prediction instead. The gate calls it; a
  // front-end without such a refit returns its refusal.
  virtual FrontEndResult refit_near(const Pose& /*T_last_curr*/) {
    FrontEndResult r;
    r.status = FrontEndStatus::refused;
    r.reason = "no refit";
    return r;
  }
  // The work on the raw scan that needs no features (StickyPillars: key-points and pillars), which the
  // pipeline runs beside feature extraction; estimate() of the same scan uses it.
  virtual void prepare(const PointCloud& /*points*/, const RingSplit& /*rings*/) {}
  // The work of estimate() that needs the features (StickyPillars: the match; A-LOAM: its whole step), which
  // the pipeline runs ahead, beside the previous scan's mapping (frame pipelining); the next estimate(), of
  // the same scan, then only reports it. Without it estimate() does it all.
  virtual void match(const Scan& /*scan*/) {}
  // Whether estimate() reads Scan::features (A-LOAM's step does; StickyPillars only for its loam fallback):
  // a caller that registers single pairs extracts them only then.
  virtual bool reads_features() const { return true; }
  // Whether prepare() or match() read the scan's ring split (StickyPillars' key-points): without such a
  // front-end and with A-LOAM's vertical-angle rings the pipeline does not split the scan by azimuth.
  virtual bool reads_rings() const { return false; }
  // Drops the reference scan (e.g. after a degenerate scan).
  virtual void reset() = 0;
};

}  // namespace sp
