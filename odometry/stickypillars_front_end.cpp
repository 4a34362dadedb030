#include "odometry/stickypillars_front_end.hpp"

#include <cmath>

#include "common/error.hpp"

namespace sp {

StickyPillarsFrontEnd::StickyPillarsFrontEnd(const StickyPillarsFrontEndConfig& cfg, const LaserOdometryConfig& loam)
    : cfg_(cfg), matcher_(cfg.matcher, weights_or_default(cfg.weights, "stickypillars.weights")) {
  if (cfg.fallback == "loam") loam_ = std::make_unique<LaserOdometry>(loam);
  else if (cfg.fallback != "cv")
    throw Error("stickypillars.fallback: '" + cfg.fallback + "' is not a fallback (expected cv or loam)");
}

StickyPillarsFrontEnd::~StickyPillarsFrontEnd() = default;

void StickyPillarsFrontEnd::prepare(const PointCloud& points, const RingSplit& rings) {
  prepared_ = matcher_.describe(points, rings);
  has_prepared_ = true;
}

void StickyPillarsFrontEnd::reset() {
  has_last_ = has_prepared_ = has_matched_ = false;
  if (loam_) loam_->reset();
}

void StickyPillarsFrontEnd::match(const Scan& scan) {
  ScanFeatures described = has_prepared_ ? std::move(prepared_)
                           : scan.rings     ? matcher_.describe(scan.points, *scan.rings)
                                            : matcher_.describe(scan.points);
  has_prepared_ = false;
  had_last_ = has_last_;
  matcher_.encode(described);  // kept with the scan: it is also the next pair's source
  before_last_ = std::move(last_);
  last_match_ = had_last_ ? matcher_.match(before_last_, described) : MatchResult{};
  last_ = std::move(described);  // this scan is the next pair's source
  has_last_ = true;
  // The fallback sees every scan, whatever the gate decides, to keep its reference current.
  if (loam_) loam_result_ = loam_->estimate(scan.features);
  has_matched_ = true;
}

FrontEndResult StickyPillarsFrontEnd::estimate(const Scan& scan) {
  if (!has_matched_) match(scan);
  has_matched_ = false;
  // The first scan, or the first after a reset: nothing to match (the A-LOAM step has taken this scan as
  // its reference).
  if (!had_last_) return FrontEndResult{};
  if (last_match_.ok()) return tracked(Pose(last_match_.T_a_b), last_match_.inliers);  // T_a_b: T_last_curr
  FrontEndResult r;
  r.status = last_match_.status == PoseStatus::ambiguous ? FrontEndStatus::ambiguous : FrontEndStatus::refused;
  r.reason = "matcher: " + to_string(last_match_.status);
  r.matches = int(last_match_.matches.size());
  if (loam_) r.alternatives.push_back(loam_result_.T_last_curr());
  return r;
}

FrontEndResult StickyPillarsFrontEnd::refit_near(const Pose& T_last_curr) {
  // The match starts from no pose, so a refit from the prediction finds the same motion, except for a pair
  // ambiguous along the road, where the prediction picks the branch.
  if (last_match_.status != PoseStatus::ambiguous) return FrontEnd::refit_near(T_last_curr);
  const MatchResult near = matcher_.refine_near(before_last_, last_, T_last_curr);
  if (near.ok()) return tracked(Pose(near.T_a_b), near.inliers);
  FrontEndResult r;
  r.status = FrontEndStatus::refused;
  r.reason = "matcher near the prediction: " + to_string(near.status);
  return r;
}

FrontEndResult StickyPillarsFrontEnd::tracked(const Pose& T_last_curr, int inliers) const {
  FrontEndResult r = FrontEndResult::from_motion(T_last_curr);
  r.status = FrontEndStatus::tracked;
  r.matches = int(last_match_.matches.size());
  r.inliers = inliers;
  return r;
}

}  // namespace sp
