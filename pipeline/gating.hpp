#pragma once
// Which initial guesses the map decides among ("a map that decides"): the one gating policy of the
// pipeline. Beyond A-LOAM, whose mapping starts from the odometry pose alone:
// - when that pose is uncertain (the front-end fell back, it disagrees with the constant-velocity
//   prediction, or the last scan fit the map poorly) scan-to-map refines the front-end's pose, the
//   constant-velocity prediction, zero motion, the constant translation without the last rotation and any
//   motion the front-end refused, each with the wider basin (MappingConfig::basin_rounds), and keeps the
//   lowest truncated cost;
// - otherwise, with the second guess on (StickyPillars: StickyPillarsFrontEndConfig::second_guess), a
//   front-end pose a little off the constant-velocity prediction is refined from both, A-LOAM's rounds.
#include <cstddef>
#include <vector>

#include "common/config.hpp"
#include "common/pose.hpp"
#include "mapping/laser_mapping.hpp"
#include "odometry/front_end.hpp"

namespace sp {

struct HypothesisConfig {
  bool enabled = true;  // false: A-LOAM's single guess (plus StickyPillars' second guess)
  // Each key: one line of why; what was measured for it is in docs/frontend_settings.md#hypotheses.
  // "Uncertain": the front-end's pose and the constant-velocity prediction differ by more than these: a
  // car's motion changes by centimetres a frame, and at a turn's start or end constant velocity spins.
  double uncertain_gap_m = 0.3;
  double uncertain_gap_deg = 1.5;
  // ... at least what a car's motion changes by in one processed step at these accelerations (x dt^2, dt
  // = frame_period_s x frame skip, at most uncertain_growth_until_s), so that speeding up or slowing down
  // alone does not widen a frame; beyond 0.5 s the bound would let a wrong pose through unwidened.
  double uncertain_acceleration = 4.0;           // m/s^2
  double uncertain_angular_acceleration = 12.0;  // deg/s^2
  double uncertain_growth_until_s = 0.5;         // s: delta 5 at 10 Hz
  // The last motion's translation without its rotation: at the end of a turn constant velocity keeps
  // turning, this guess stops.
  bool constant_translation = true;
  // Zero motion (the last pose): a stop, or a fresh run whose prior is zero anyway (deduplicated then).
  bool zero_motion = true;
  // ... only when a car can stop within one processed step (the last step at most max_deceleration x
  // (frame_period x frame skip)^2 long): in a corridor the map cannot tell an along-track shift, and zero
  // motion, which lays the scan onto the last one mapped, wins there when it is offered.
  double max_deceleration = 8.0;  // m/s^2, an emergency stop
  double frame_period_s = 0.1;    // s between two frames of the sequence (KITTI: 10 Hz)
  // Guesses closer than these to an earlier one are dropped (refining both would give the same pose).
  double duplicate_gap_m = 0.02;
  double duplicate_gap_deg = 0.1;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("uncertain_gap_m", uncertain_gap_m, {0, 1e6});
    v("uncertain_gap_deg", uncertain_gap_deg, {0, 360});
    v("uncertain_acceleration", uncertain_acceleration, {0, 1e6});
    v("uncertain_angular_acceleration", uncertain_angular_acceleration, {0, 1e6});
    v("uncertain_growth_until_s", uncertain_growth_until_s, {0, 1e6});
    v("constant_translation", constant_translation);
    v("zero_motion", zero_motion);
    v("max_deceleration", max_deceleration, {0, 1e6});
    v("frame_period_s", frame_period_s, {1e-6, 1e3});
    v("duplicate_gap_m", duplicate_gap_m, {0, 1e6});
    v("duplicate_gap_deg", duplicate_gap_deg, {0, 360});
  }
};

// The second guess: the constant-velocity prediction beside a front-end pose farther than the gap from it,
// once two scans are in the map. Resolved by the front-end factory (pipeline/front_end_factory.hpp).
struct SecondGuessPolicy {
  bool enabled = false;
  double gap_m = 0, gap_deg = 0;
};

// The kinematic gate: a front-end motion whose translation differs from the last refined motion by more
// than a car can change it within one processed step is refused, and the constant-velocity prediction
// stands in. Resolved by the front-end factory (StickyPillarsFrontEndConfig::max_acceleration).
struct KinematicPolicy {
  bool enabled = false;
  double max_acceleration = 0;  // m/s^2
  double min_change_m = 0;      // the bound's floor (the estimates' own noise)
};

struct GatingPolicy {
  HypothesisConfig hypotheses;
  SecondGuessPolicy second_guess;
  KinematicPolicy kinematics;
  std::size_t frame_skip = 1;  // frames between two processed scans (sp_odom --skip)
};

// How far a car's motion over one processed step can change from one step to the next, in metres:
// max(min_change_m, max_acceleration x (frame_period_s x frame_skip)^2).
double max_step_change(const GatingPolicy& policy);

// The kinematic gate on a front-end's result, given the last refined motion (the constant-velocity
// prediction). A tracked pose beyond max_step_change of it is refused: the prediction replaces it as a
// fallback. A refused motion (the front-end's own, or its alternatives) beyond the bound is offered to the
// map only when the last scan fit poorly, where the last motion itself may be wrong: in a corridor the map
// cannot tell an along-track shift, and a motion that puts the scan onto the last one wins there.
FrontEndResult gate_kinematics(const GatingPolicy& policy, const FrontEndResult& fe, const Pose& T_last_curr,
                               bool last_poor_fit);

// What the pipeline knows when a scan is to be mapped (world poses; T_last_curr: the last refined motion).
struct GuessInputs {
  Pose T_w_guess;         // the front-end's pose, corrected by the map (guess 0 of LaserMapping::process)
  Pose T_w_last;          // the last refined pose
  Pose T_last_curr;       // the last refined motion (the constant-velocity prediction is T_w_last * it)
  const FrontEndResult* front_end = nullptr;  // its fallback flag and refused motions (alternatives)
  bool last_poor_fit = false;                 // the last scan fit the map poorly
  std::size_t mapped_frames = 0;              // scans in the map: none, no guesses at all
  // A motion has been refined: before it, T_last_curr is the identity, a prediction of nothing.
  bool motion_measured() const { return mapped_frames > 1; }
};

// The guesses for LaserMapping::process: when uncertain all hypotheses widened; otherwise the second guess
// when due, with all hypotheses as the rescue of a poor fit.
MappingGuesses choose_guesses(const GatingPolicy& policy, const GuessInputs& in);

}  // namespace sp
