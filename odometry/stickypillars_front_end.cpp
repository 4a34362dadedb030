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

FrontEndResult StickyPillarsFrontEnd::fall_back(const FrontEndResult& predicted, const std::string& why) const {
  FrontEndResult r = loam_ ? loam_result_ : predicted;
  r.status = FrontEndStatus::tracked;
  r.fallback = true;
  r.fallback_reason = why;
  return r;
}

FrontEndResult StickyPillarsFrontEnd::estimate(const Scan& scan, const MotionPrior& prior) {
  if (!has_matched_) match(scan);
  has_matched_ = false;
  const FrontEndResult predicted = FrontEndResult::from_motion(prior.T_last_curr);  // the last refined motion
  if (!had_last_) {
    // The first scan, or the first after a reset: nothing to match. The prediction stands in (identity at
    // the start), and the A-LOAM fallback has taken this scan as its reference.
    FrontEndResult r = predicted;
    r.status = FrontEndStatus::initialising;
    return r;
  }
  if (last_match_.status == PoseStatus::ambiguous && prior.known && cfg_.ambiguity_gap_m > 0) {
    const MatchResult near = matcher_.refine_near(before_last_, last_, predicted.T_last_curr());
    if (near.ok() && !pose_gap(predicted.T_last_curr(), Pose(near.T_a_b))
                          .exceeds(cfg_.ambiguity_gap_m, cfg_.ambiguity_gap_deg)) {
      FrontEndResult r = tracked(Pose(near.T_a_b), near.inliers);
      r.placed_by_prior = true;
      return r;
    }
  }
  if (!last_match_.ok()) {
    FrontEndResult r = fall_back(predicted, "matcher: " + to_string(last_match_.status));
    r.ambiguous = last_match_.status == PoseStatus::ambiguous;
    return r;
  }

  const Pose T(last_match_.T_a_b);  // maps the current scan (B) into the last one (A): T_last_curr
  if (prior.known) {
    const PoseGap gap = pose_gap(predicted.T_last_curr(), T);
    if (gap.exceeds(cfg_.max_prediction_gap_m, cfg_.max_prediction_gap_deg)) {
      FrontEndResult r = fall_back(predicted, "matcher disagrees with the motion prediction by " +
                                                  std::to_string(gap.metres) + " m, " + std::to_string(gap.degrees) +
                                                  " deg");
      r.alternatives.push_back(T);  // the map may still find the matcher right (a wrong prediction at a turn)
      return r;
    }
  }
  return tracked(T, last_match_.inliers);
}

FrontEndResult StickyPillarsFrontEnd::tracked(const Pose& T_last_curr, int inliers) const {
  FrontEndResult r = FrontEndResult::from_motion(T_last_curr);
  r.status = FrontEndStatus::tracked;
  r.matches = int(last_match_.matches.size());
  r.inliers = inliers;
  return r;
}

}  // namespace sp
