#pragma once
// The motion gate: the odometry's one motion model (constant velocity in the refined trajectory, or constant
// acceleration along the path beyond the deviation bound: MotionGateConfig::predict_acceleration) and every
// decision that compares a measured motion with its prediction. Front-ends measure (odometry/front_end.hpp);
// the gate decides which motion the odometry takes, whether the map scores the prediction beside it, when
// the map decides among all hypotheses with the wider basin, and when the prediction stands in. The same gate
// serves every front-end. Evidence for each key: docs/frontend_settings.md#the-motion-gate.
//
// It works in step time dt = frame_period_s x frame delta, with two bounds on the deviation of a measured
// motion from the prediction (T_pred^-1 T_measured):
// - the deviation bound: deviation_sigmas x the deviation it has learnt online (the RMS deviation of the
//   refined motions from their predictions, KISS-ICP's adaptive threshold), never below that many times the
//   estimates' own noise (noise_m, noise_deg) nor above the map's fine basin. Beyond it a frame is
//   uncertain; beyond a deviation_sigmas-th of it the map scores the prediction beside the front-end's
//   motion (the second guess);
// - the kinematic bound on the translation: max(deviation bound, max_acceleration x dt^2), what a car can
//   change its motion by within one step. A motion beyond it is refused once the prediction is trusted.
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "common/config.hpp"
#include "common/pose.hpp"
#include "mapping/laser_mapping.hpp"
#include "odometry/front_end.hpp"

namespace sp {

struct MotionGateConfig {
  // false: every measured motion is taken as it is (A-LOAM): no refusal, no second guess, no refit of an
  // ambiguous pair; the map's hypotheses still widen an uncertain frame and rescue a poor fit.
  bool enabled = true;
  double frame_period_s = 0.1;  // s between two frames of the sequence (KITTI: 10 Hz)
  // m/s^2, an emergency stop: a car's motion over one step changes by at most this x dt^2, and a car moving
  // a step longer than that cannot stand still one step later (zero motion is then no hypothesis).
  double max_acceleration = 8.0;
  // The estimates' noise, the deviation bound's unit until it has learnt more: the matcher's error on a
  // pair (a few centimetres, a tenth of a degree) with a margin; a car's motion changes by less in a frame.
  double noise_m = 0.1;
  double noise_deg = 0.5;
  double deviation_sigmas = 3.0;  // the deviation bound in learnt deviations (KISS-ICP: 3 sigma)
  // The prediction keeps the last motion's change of length (constant acceleration along the path) when that
  // change exceeds the deviation bound, where constant velocity would leave the next frame uncertain: a car
  // that accelerates by a changes its step by a x dt^2 (1.5 m/s^2: 1.5 cm at 10 Hz, 1.5 m over a second),
  // beyond the map's fine basin at a large frame delta. Within the bound the change may be the estimates'
  // own (a highway's along-track noise), which extrapolated would double, and constant velocity predicts.
  bool predict_acceleration = true;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("frame_period_s", frame_period_s, {1e-6, 1e3});
    v("max_acceleration", max_acceleration, {0, 1e6});
    v("noise_m", noise_m, {1e-6, 1e6});
    v("noise_deg", noise_deg, {1e-6, 360});
    v("deviation_sigmas", deviation_sigmas, {1, 100});
    v("predict_acceleration", predict_acceleration);
  }
};

// The hypotheses the map decides among when the gate widens a frame or rescues a poor fit.
struct HypothesisConfig {
  bool enabled = true;  // false: A-LOAM's single guess (plus the gate's second guess)
  // The last motion's translation without its rotation: at the end of a turn constant velocity keeps
  // turning, this guess stops.
  bool constant_translation = true;
  // Zero motion (the last pose): a stop, or a fresh run whose prior is zero anyway (deduplicated then), when
  // a car can stop within the step (MotionGateConfig::max_acceleration).
  bool zero_motion = true;
  // Where the front-end measured nothing (refused, held): the last length changed as over the last two
  // motions (constant acceleration) turning as the last motion did, and the last and that length along the
  // heading without a turn. Over a step of a second or more a car that changes its speed or ends a turn is
  // metres off constant velocity, beyond the map's basin (docs/frontend_settings.md#hypotheses).
  bool constant_acceleration = true;
  // m/s; > 0 and the gate enabled: the first motion is scored beside guesses along the heading, two fine
  // basins apart, up to this speed x the step time: a car moves along its heading, and every such motion then
  // lies within the fine basin of one guess. A local step (A-LOAM's) or none (constant velocity) cannot see
  // a first motion beyond its basin, and a matcher's first pair may be aliased along guard rails.
  double first_motion_speed = 25.0;
  // deg/s; those guesses also turn, at most this fast (KITTI 00-10's reference turns at up to 48 deg/s) and
  // within the lateral acceleration MotionGateConfig::max_acceleration: a sequence may start in a bend.
  double first_motion_yaw_rate_deg = 45.0;
  // Guesses closer than these to an earlier one are dropped (refining both would give the same pose).
  double duplicate_gap_m = 0.02;
  double duplicate_gap_deg = 0.1;
  // A widened frame's guesses are ranked two by two on the feature points both match
  // (MappingGuesses::on_common_points), as the first motion's are, not by the truncated cost over all points:
  // that cost counts a point the map cannot hold under a guess (ahead of what the map has seen) as a misfit,
  // so a guess that moves less is preferred, and where the map fixes little along the road (a highway) that
  // alone picks it (docs/frontend_settings.md#rank_on_common_points). false: by the cost (the first motion
  // still on common points).
  bool rank_on_common_points = true;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("constant_translation", constant_translation);
    v("zero_motion", zero_motion);
    v("constant_acceleration", constant_acceleration);
    v("first_motion_speed", first_motion_speed, {0, 1e3});
    v("first_motion_yaw_rate_deg", first_motion_yaw_rate_deg, {0, 1e3});
    v("duplicate_gap_m", duplicate_gap_m, {0, 1e6});
    v("duplicate_gap_deg", duplicate_gap_deg, {0, 360});
    v("rank_on_common_points", rank_on_common_points);
    for (const char* key : {"uncertain_gap_m", "uncertain_gap_deg", "uncertain_acceleration",
                            "uncertain_angular_acceleration", "uncertain_growth_until_s"})
      v.moved(key, "an uncertain frame is one beyond the motion gate's deviation bound (gate.noise_m, gate.noise_deg, "
                   "gate.deviation_sigmas)");
    v.moved("max_deceleration", "use gate.max_acceleration");
    v.moved("frame_period_s", "use gate.frame_period_s");
  }
};

// What the gate decided for a frame.
enum class GateDecision {
  none,             // no decision: the first scan, or a degenerate one (its pose predicted)
  initialising,     // the front-end had no reference scan: the prediction is the motion
  predicted,        // the front-end measures nothing (constant velocity): the prediction is the motion
  accepted,         // the measured motion agrees with the prediction within the estimates' noise
  second_guess,     // ... beyond the noise: the map scores the prediction beside it
  uncertain,        // ... beyond the deviation bound: the map decides among all hypotheses, widened
  placed_by_prior,  // an ambiguous pair refitted near the prediction (FrontEnd::refit_near), within the bound
  held,             // the prediction stands in for a motion beyond the kinematic bound or an ambiguous pair
  refused,          // the front-end found no motion: the prediction stands in, and is no longer trusted
};
const char* to_string(GateDecision decision);

// One frame's record (NN_diagnostics.tsv; summed in NN_summary.json): what was measured, how far from the
// prediction, what the gate decided and why, and which guess the map kept.
struct GateRecord {
  GateDecision decision = GateDecision::none;
  FrontEndStatus measured = FrontEndStatus::initialising;  // the front-end's own status
  std::string why;          // for held and refused: the reason
  PoseGap deviation;        // of the measured motion from the prediction (0: none measured or no prediction)
  PoseGap bound;            // the deviation bound of this frame
  double kinematic_bound_m = 0;
  bool trusted = false;     // the prediction was trusted (a refusal possible)
  bool wide = false;        // the map decided among the hypotheses with the wider basin
  bool rescued = false;     // refined again, widened, after a poor fit
  // The guess the map kept: front-end, prediction, refit, alternative, straight, accelerating, steady, ahead,
  // zero, forward (the first motion's arcs).
  std::string kept = "-";
  int guesses = 0;          // guesses the map was given (the first one included; 0: not mapped)

  bool fallback() const { return decision == GateDecision::held || decision == GateDecision::refused; }
};

class MotionGate {
 public:
  // basin: the map's fine basin (fine_basin of the mapping config): a deviation beyond it is uncertain
  // whatever the learnt deviation, because the fine rounds cannot pull a guess that far (infinite: no cap).
  MotionGate(const MotionGateConfig& cfg, const HypothesisConfig& hypotheses, std::size_t frame_skip,
             const PoseGap& basin = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()});

  double step_time_s() const { return step_time_s_; }
  PoseGap deviation_bound() const;
  double kinematic_bound_m() const;
  // The prediction of the next scan's motion (the last refined motion, its length changed as over the last two
  // with MotionGateConfig::predict_acceleration; the identity before the first).
  const Pose& T_pred() const { return T_pred_; }
  Pose predict(const Pose& T_w_last) const { return T_w_last * T_pred_; }

  struct Decision {
    Pose T_last_curr = Pose::Identity();  // the motion the odometry takes
    std::vector<Pose> alternatives;       // other motions offered to the map when widened
    std::optional<Pose> refit;            // the front-end's step again from the prediction (refit_near)
    GateRecord record;
    // The guesses given to the map, by name, in LaserMapping::process's order (guess 0 first).
    std::vector<std::string> guess_names;
  };
  // Decides on the front-end's measurement of this scan (the front-end's refit_near may be called).
  Decision decide(FrontEnd& front_end, const FrontEndResult& measured) const;
  // The guesses for LaserMapping::process: the decision's guess 0 is T_w_guess (the map-corrected odometry
  // pose); none for the first scan of the map.
  MappingGuesses guesses(Decision& d, const Pose& T_w_guess, const Pose& T_w_last, std::size_t mapped_frames) const;
  // After mapping: records the kept guess, learns the deviation and whether the next prediction is trusted.
  void observe(Decision& d, const Pose& T_w_last, const MappingResult& m);
  // A scan that was neither matched nor mapped (degenerate): its pose T_w_curr (the prediction) stands.
  void observe_unmapped(const Pose& T_w_last, const Pose& T_w_curr);

 private:
  // The first motion's guesses in the last scan's frame (HypothesisConfig::first_motion_speed).
  std::vector<Pose> first_motion_arcs() const;
  bool predicts() const { return motions_ > 0; }  // a motion has been refined: the prediction predicts
  // The last motion's length changed as over the last two (T_before_last_ -> T_last_curr_): 2 |t_k| - |t_k-1|.
  double accelerated_length() const;
  // The last motion with that length; none when either is no motion or the length would not be positive.
  std::optional<Pose> accelerated() const;
  void update_prediction();
  // For a measured motion beyond the deviation bound: the front-end's refit from the prediction (Decision::refit).
  void refit_near_prediction(FrontEnd& front_end, Decision& d) const;
  void learn(const PoseGap& deviation);

  MotionGateConfig cfg_;
  HypothesisConfig hypotheses_;
  double step_time_s_ = 0.1;
  PoseGap basin_;
  Pose T_last_curr_ = Pose::Identity();
  Pose T_before_last_ = Pose::Identity();  // the motion before T_last_curr_ (when motions_ >= 2)
  Pose T_pred_ = Pose::Identity();         // the prediction (T_last_curr_, or accelerated())
  std::size_t frames_ = 0;    // scans observed
  std::size_t motions_ = 0;   // refined motions observed
  bool trusted_ = false;      // the last refined motion was checked against a prediction and fit the map
  bool last_poor_fit_ = false;
  // The learnt deviation: sums of squared deviations of trusted refined motions from their predictions.
  double deviation_sq_m_ = 0, deviation_sq_deg_ = 0;
  std::size_t deviations_ = 0;
};

}  // namespace sp
