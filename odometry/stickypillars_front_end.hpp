#pragma once
// The StickyPillars front-end: the learned matcher replaces A-LOAM's frame-to-frame
// step. Each scan is described once (key-points + pillars, matcher/stickypillars.hpp) and kept as the
// source of the next pair; the match gives T_last_curr through the confidence filter, weighted SVD and
// RANSAC, and scan-to-map mapping refines it (paper Sec. 4.2).
//
// Beyond the paper: when the matcher refuses (too few inliers, a degenerate spread) or its motion
// disagrees wildly with the motion model's prior (constant velocity), the front-end falls back to that prior
// or to the A-LOAM step (configurable) and says so in FrontEndResult::fallback, which the pipeline counts.
#include <memory>
#include <string>

#include "matcher/matcher_config.hpp"
#include "matcher/stickypillars.hpp"
#include "odometry/front_end.hpp"
#include "odometry/laser_odometry.hpp"

namespace sp {

struct StickyPillarsFrontEndConfig {
  // Each key: one line of why; what was measured for it (worlds, before/after) is in
  // docs/frontend_settings.md, by key.
  std::string weights;             // safetensors file; "" = the shipped models/stickypillars.safetensors
  std::string fallback = "cv";     // cv (constant velocity) | loam (A-LOAM frame-to-frame step)
  // The matcher's motion is distrusted beyond these from the constant-velocity prediction (once a motion is
  // known): a car's motion changes by centimetres a frame, a wrong match by metres.
  double max_prediction_gap_m = 2.0;
  double max_prediction_gap_deg = 10.0;
  // The kinematic gate (pipeline/gating.hpp): a motion whose translation changes from the last one by more
  // than max(min_step_change_m, max_acceleration x dt^2) is refused, because guard rails that run with the
  // car make the matcher's motion come out near zero on a highway. 0: off.
  double max_acceleration = 8.0;   // m/s^2, an emergency stop (as hypotheses.max_deceleration)
  double min_step_change_m = 0.3;  // m
  // A pair refused as ambiguous along the road (pose.consensus.ambiguity_*) is refitted from the prediction
  // (StickyPillarsMatcher::refine_near) and tracked within these of it: the prior picks the branch, the
  // key-points place it; half the alternatives' least spacing (1.5 m) less a margin. 0: fall back.
  double ambiguity_gap_m = 0.5;
  double ambiguity_gap_deg = 2.0;
  double mapping_plane_leaf = 0.8;  // m; the scan-to-map plane leaf at delta 1 (A-LOAM's; the paper uses 1.0)
  // m; the map's plane leaf at delta 1 (mapping.map_plane_leaf): a denser map under the 0.8 m scan; at
  // deltas > 1 the map takes the scan's leaf.
  double mapping_map_plane_leaf = 0.5;
  // m; the plane leaf at frame deltas 2 .. mapping_far_skip - 1 and from mapping_far_skip on: a skipped
  // frame leaves the mapping more time, and a map of fewer scans needs more of each.
  double mapping_plane_leaf_skipping = 0.3;
  double mapping_plane_leaf_far_skipping = 0.4;
  int mapping_far_skip = 6;
  // mapping.rounds plus this many rounds a skipped frame: its guess lies farther from the truth.
  int mapping_rounds_per_skip = 1;
  // Beyond the paper: a front-end pose this far from the constant-velocity prediction is scored beside it
  // by the map (the map decides), so that a few frames of matcher error do not pull the map along.
  bool second_guess = true;
  double second_guess_gap_m = 0.1;
  double second_guess_gap_deg = 0.3;
  // The matcher as the front-end runs it: RANSAC first and the consensus only where RANSAC refuses, no
  // ground step (the map sets roll, pitch and z anyway), and four of sp_match's defaults changed (RANSAC's
  // pose only from 12 inliers, no refit on the candidates, no fill off the ground, no last refits).
  MatcherConfig matcher = [] {
    MatcherConfig m;
    m.pose.estimator = "ransac_then_consensus";
    m.pose.ground.enabled = false;
    m.pose.ransac_polish = false;
    m.pose.ransac_accept_inliers = 12;
    m.pose.final_inlier_distance = 0;
    m.keypoints.structure.fill_off_ground = false;
    return m;
  }();

  template <class V>
  void visit(V& v) {
    v("weights", weights);
    v("fallback", fallback);
    v("max_prediction_gap_m", max_prediction_gap_m, {0, 1e6});
    v("max_prediction_gap_deg", max_prediction_gap_deg, {0, 360});
    v("max_acceleration", max_acceleration, {0, 1e6});
    v("min_step_change_m", min_step_change_m, {0, 1e6});
    v("ambiguity_gap_m", ambiguity_gap_m, {0, 1e6});
    v("ambiguity_gap_deg", ambiguity_gap_deg, {0, 360});
    v("mapping_plane_leaf", mapping_plane_leaf, {0, 10});
    v("mapping_map_plane_leaf", mapping_map_plane_leaf, {0, 10});
    v("mapping_plane_leaf_skipping", mapping_plane_leaf_skipping, {0, 10});
    v("mapping_plane_leaf_far_skipping", mapping_plane_leaf_far_skipping, {0, 10});
    v("mapping_far_skip", mapping_far_skip, {2, 1000000});
    v("mapping_rounds_per_skip", mapping_rounds_per_skip, {0, 100});
    v("second_guess", second_guess);
    v("second_guess_gap_m", second_guess_gap_m, {0, 1e6});
    v("second_guess_gap_deg", second_guess_gap_deg, {0, 360});
    v.section("matcher", matcher);
  }
};

class StickyPillarsFrontEnd : public FrontEnd {
 public:
  // Throws sp::Error when the weights are missing or do not fit, or the fallback is unknown.
  StickyPillarsFrontEnd(const StickyPillarsFrontEndConfig& cfg, const LaserOdometryConfig& loam);
  ~StickyPillarsFrontEnd() override;

  std::string name() const override { return "stickypillars"; }
  FrontEndResult estimate(const Scan& scan, const MotionPrior& prior) override;
  void prepare(const PointCloud& points, const RingSplit& rings) override;  // describes the scan (key-points + pillars)
  void match(const Scan& scan) override;             // matches it with the last scan (and runs the fallback)
  bool reads_rings() const override { return true; }  // the key-points are selected along the rings
  void reset() override;

  const StickyPillarsMatcher& matcher() const { return matcher_; }
  const MatchResult& last_match() const { return last_match_; }

 private:
  FrontEndResult fall_back(const FrontEndResult& predicted, const std::string& why) const;
  FrontEndResult tracked(const Pose& T_last_curr, int inliers) const;  // the matcher's motion, with last_match_'s count

  StickyPillarsFrontEndConfig cfg_;
  StickyPillarsMatcher matcher_;
  std::unique_ptr<LaserOdometry> loam_;  // only with fallback: loam (fed every scan to keep its reference)
  ScanFeatures last_;                    // the previous scan's key-points and pillars (reused as the source)
  ScanFeatures before_last_;             // the source of the last match (for refine_near), until the next
  ScanFeatures prepared_;                // this scan's, from prepare()
  bool has_last_ = false, has_prepared_ = false;
  // match()'s results, taken by the next estimate(): whether there was a last scan, the match, the fallback's.
  bool has_matched_ = false, had_last_ = false;
  MatchResult last_match_;
  FrontEndResult loam_result_;
};

}  // namespace sp
