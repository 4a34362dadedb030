#pragma once
// The StickyPillars front-end: the learned matcher replaces A-LOAM's frame-to-frame
// step. Each scan is described once (key-points + pillars, matcher/stickypillars.hpp) and kept as the
// source of the next pair; the match gives T_last_curr through the confidence filter, weighted SVD and
// RANSAC, and scan-to-map mapping refines it (paper Sec. 4.2). It measures: whether its motion is taken,
// and what stands in when the matcher refuses, the motion gate decides (pipeline/motion_gate.hpp).
#include <memory>
#include <string>

#include "matcher/matcher_config.hpp"
#include "matcher/stickypillars.hpp"
#include "odometry/front_end.hpp"
#include "odometry/laser_odometry.hpp"

namespace sp {

struct StickyPillarsFrontEndConfig {
  // Each key: one line of why; the evidence is in docs/frontend_settings.md, by key.
  std::string weights;          // safetensors file; "" = the shipped models/stickypillars.safetensors
  // What else is measured when the matcher refuses: cv (nothing: the gate's prediction stands in) | loam
  // (the A-LOAM step, run on every scan, is offered to the map beside the prediction).
  std::string fallback = "cv";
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
    // The policy keys this front-end held once: the motion gate and the map decide for every front-end.
    for (const char* key : {"max_prediction_gap_m", "max_prediction_gap_deg", "ambiguity_gap_m", "ambiguity_gap_deg",
                            "second_guess_gap_m", "second_guess_gap_deg"})
      v.moved(key, "the motion gate's bounds follow from gate.noise_m, gate.noise_deg and gate.deviation_sigmas");
    v.moved("max_acceleration", "use gate.max_acceleration");
    v.moved("min_step_change_m", "the kinematic bound's floor is the gate's deviation bound (gate.noise_m)");
    v.moved("second_guess", "use gate.enabled");
    v.moved("mapping_plane_leaf", "use mapping.plane_leaf");
    v.moved("mapping_map_plane_leaf", "use mapping.map_plane_leaf");
    for (const char* key : {"mapping_plane_leaf_skipping", "mapping_plane_leaf_far_skipping", "mapping_far_skip"})
      v.moved(key, "the plane leaf follows the step time: use mapping.min_plane_leaf");
    v.moved("mapping_rounds_per_skip", "use mapping.rounds_per_skipped_frame");
    v.section("matcher", matcher);
  }
};

class StickyPillarsFrontEnd : public FrontEnd {
 public:
  // Throws sp::Error when the weights are missing or do not fit, or the fallback is unknown.
  StickyPillarsFrontEnd(const StickyPillarsFrontEndConfig& cfg, const LaserOdometryConfig& loam);
  ~StickyPillarsFrontEnd() override;

  std::string name() const override { return "stickypillars"; }
  FrontEndResult estimate(const Scan& scan) override;
  // An ambiguous pair refitted from T_last_curr (StickyPillarsMatcher::refine_near); any other is refused.
  FrontEndResult refit_near(const Pose& T_last_curr) override;
  void prepare(const PointCloud& points, const RingSplit& rings) override;  // describes the scan (key-points + pillars)
  void match(const Scan& scan) override;             // matches it with the last scan (and runs the fallback)
  bool reads_rings() const override { return true; }  // the key-points are selected along the rings
  bool reads_features() const override { return loam_ != nullptr; }
  void reset() override;

  const StickyPillarsMatcher& matcher() const { return matcher_; }
  const MatchResult& last_match() const { return last_match_; }

 private:
  FrontEndResult tracked(const Pose& T_last_curr, int inliers) const;  // the matcher's motion, with last_match_'s count

  StickyPillarsFrontEndConfig cfg_;
  StickyPillarsMatcher matcher_;
  std::unique_ptr<LaserOdometry> loam_;  // only with fallback loam (fed every scan to keep its reference)
  ScanFeatures last_;                    // the previous scan's key-points and pillars (reused as the source)
  ScanFeatures before_last_;             // the source of the last match (for refine_near), until the next
  ScanFeatures prepared_;                // this scan's, from prepare()
  bool has_last_ = false, has_prepared_ = false;
  // match()'s results, taken by the next estimate(): whether there was a last scan, the match, the A-LOAM step's.
  bool has_matched_ = false, had_last_ = false;
  MatchResult last_match_;
  FrontEndResult loam_result_;
};

}  // namespace sp
