// The motion gate (pipeline/motion_gate.hpp): every decision against the prediction, the map's guesses it
// picks, what it learns; the map's settings in step time (mapping/laser_mapping.hpp: for_step); the
// front-end factory; old keys that now say where they went.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/config.hpp"
#include "common/error.hpp"
#include "odometry/front_end_factory.hpp"
#include "pipeline/motion_gate.hpp"
#include "pipeline/odometry_pipeline.hpp"
#include "pipeline/pipeline_config.hpp"

namespace {

sp::Pose motion(double x, double yaw_deg) {
  sp::Pose T = sp::Pose::Identity();
  T.translation() = Eigen::Vector3d(x, 0, 0);
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

bool holds(const std::vector<sp::Pose>& list, const sp::Pose& T) {
  for (const sp::Pose& P : list)
    if (!sp::pose_gap(P, T).exceeds(1e-9, 1e-5)) return true;
  return false;
}

bool same(const sp::Pose& A, const sp::Pose& B) { return !sp::pose_gap(A, B).exceeds(1e-9, 1e-5); }

sp::FrontEndResult result(sp::FrontEndStatus status, const sp::Pose& T = sp::Pose::Identity()) {
  sp::FrontEndResult r = sp::FrontEndResult::from_motion(T);
  r.status = status;
  return r;
}

sp::FrontEndResult tracked(const sp::Pose& T) { return result(sp::FrontEndStatus::tracked, T); }

// A front-end whose refit is scripted (and counted); the gate never calls estimate().
struct ScriptedFrontEnd : sp::FrontEnd {
  sp::FrontEndResult refit;
  int refits = 0;
  std::string name() const override { return "scripted"; }
  sp::FrontEndResult estimate(const sp::Scan&) override { return {}; }
  sp::FrontEndResult refit_near(const sp::Pose&) override {
    ++refits;
    return refit;
  }
  void reset() override {}
};

// A run of the gate with the map agreeing exactly with each decided motion (unless told otherwise).
struct GateRun {
  sp::MotionGate gate;
  ScriptedFrontEnd front_end;
  sp::Pose T_w_last = sp::Pose::Identity();
  std::size_t mapped = 0;

  explicit GateRun(std::size_t skip, sp::MotionGateConfig cfg = {}, sp::HypothesisConfig hyp = {},
                   const sp::PoseGap& basin = {std::numeric_limits<double>::infinity(),
                                               std::numeric_limits<double>::infinity()})
      : gate(cfg, hyp, skip, basin) {}

  // Decides on `m`, builds the guesses, and lets the map refine to `T_refined` (default: the decided motion).
  sp::MotionGate::Decision frame(const sp::FrontEndResult& m, const sp::Pose* T_refined = nullptr,
                                 bool poor_fit = false, sp::MappingGuesses* guesses = nullptr) {
    sp::MotionGate::Decision d = gate.decide(front_end, m);
    const sp::MappingGuesses g = gate.guesses(d, T_w_last * d.T_last_curr, T_w_last, mapped);
    if (guesses != nullptr) *guesses = g;
    sp::MappingResult r;
    r.matched = mapped > 0;
    r.poor_fit = poor_fit;
    r.T_w_curr = T_w_last * (T_refined != nullptr ? *T_refined : d.T_last_curr);
    gate.observe(d, T_w_last, r);
    T_w_last = r.T_w_curr;
    ++mapped;
    return d;
  }
  // The first scan and three steps of `step`: the prediction is `step`, measured and trusted.
  void cruise(const sp::Pose& step) {
    frame(result(sp::FrontEndStatus::initialising));
    for (int i = 0; i < 3; ++i) frame(tracked(step));
  }
};

}  // namespace

TEST(MotionGate, NoGuessesBeforeTheMapHoldsAScan) {
  GateRun run(5);
  sp::MappingGuesses g;
  const sp::MotionGate::Decision d = run.frame(result(sp::FrontEndStatus::initialising), nullptr, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::initialising);
  EXPECT_TRUE(g.others.empty());
  EXPECT_TRUE(g.rescue.empty());
  EXPECT_FALSE(g.wide);
}

// Delta 5 (0.5 s): a car can stop from 1 m a step (8 m/s^2 x 0.25 s^2 = 2 m), so zero motion is a hypothesis.
TEST(MotionGate, AnAgreeingMotionIsAcceptedWithTheHypothesesKeptForARescue) {
  GateRun run(5);
  const sp::Pose step = motion(1.0, 2.0);
  run.cruise(step);
  sp::MappingGuesses g;
  const sp::MotionGate::Decision d = run.frame(tracked(step * motion(0.05, 0)), nullptr, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::accepted);
  EXPECT_TRUE(d.record.trusted);
  EXPECT_NEAR(d.record.deviation.metres, 0.05, 1e-9);
  EXPECT_FALSE(g.wide);
  EXPECT_TRUE(g.others.empty());
  ASSERT_EQ(g.rescue.size(), 3u);  // the prediction, the constant translation, zero motion
  EXPECT_EQ(d.guess_names, (std::vector<std::string>{"front-end", "prediction", "straight", "zero"}));
  EXPECT_EQ(d.record.kept, "front-end");
}

// At delta 1 the bound is 3 x the noise (0.3 m, 1.5 deg): 0.2 m is beyond the noise (0.1 m), within the bound.
TEST(MotionGate, BeyondTheNoiseTheMapScoresThePredictionBeside) {
  GateRun run(1);
  const sp::Pose step = motion(1.0, 0.5);
  run.cruise(step);
  sp::MappingGuesses g;
  sp::MotionGate::Decision d = run.frame(tracked(step * motion(0.2, 0)), &step, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::second_guess);
  EXPECT_FALSE(g.wide);
  ASSERT_EQ(g.others.size(), 1u);
  EXPECT_TRUE(same(g.others[0], run.T_w_last));
  EXPECT_EQ(d.guess_names[1], "prediction");
  sp::MotionGateConfig off;
  off.enabled = false;  // A-LOAM: the measured motion alone (the hypotheses stay a rescue)
  GateRun plain(1, off);
  plain.cruise(step);
  d = plain.frame(tracked(step * motion(0.2, 0)), nullptr, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::accepted);
  EXPECT_TRUE(g.others.empty());
}

TEST(MotionGate, BeyondTheDeviationBoundTheMapDecidesAmongAllHypothesesWidened) {
  GateRun run(1);
  const sp::Pose step = motion(1.0, 0.5);
  run.cruise(step);
  sp::MappingGuesses g;
  const sp::MotionGate::Decision d = run.frame(tracked(step * motion(0.1, 2.0)), &step, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::uncertain);
  EXPECT_TRUE(g.wide);
  EXPECT_TRUE(holds(g.others, run.T_w_last));  // ... before this frame: the prediction from the last pose
  EXPECT_TRUE(g.rescue.empty());
  EXPECT_EQ(d.record.kept, "front-end");
}

// The first motion has no refined motion to be checked against: the "prediction" is the identity, and a
// front-end motion far from it is neither uncertain nor refused (a highway's first step at 1.3 m); the map
// widens it, from it alone (zero motion is no guess: guard rails that run with the car favour it).
TEST(MotionGate, TheFirstMotionIsNotCheckedAgainstAnUnmeasuredPrediction) {
  GateRun run(1);
  run.frame(result(sp::FrontEndStatus::initialising));
  sp::MappingGuesses g;
  sp::MotionGate::Decision d = run.frame(tracked(motion(1.3, 0.5)), nullptr, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::accepted);
  EXPECT_FALSE(d.record.trusted);
  EXPECT_TRUE(g.wide);
  EXPECT_TRUE(g.others.empty());
  EXPECT_TRUE(g.rescue.empty());
  // The second motion is checked against the first but cannot be refused: the first was not checked.
  d = run.frame(tracked(motion(0.2, 0.5)));
  EXPECT_EQ(d.record.decision, sp::GateDecision::uncertain);
  EXPECT_FALSE(d.record.trusted);
  // Only now is the prediction trusted.
  d = run.frame(tracked(motion(0.2, 0.5)));
  EXPECT_TRUE(d.record.trusted);
}

// The first motion (nothing predicts it, and the map holds one scan) is scored beside guesses on the arcs a
// car can drive: two fine basins apart in length up to first_motion_speed x the step time, and two fine
// basins of rotation apart in yaw up to first_motion_yaw_rate x the step time and the lateral
// acceleration's bound; the map ranks them on their common points. None with the gate off.
TEST(MotionGate, TheFirstMotionIsSearchedAlongTheArcsACarDrives) {
  const sp::PoseGap basin{1.0, 5.7};
  const auto first_guesses = [&](sp::FrontEnd& fe, sp::MotionGateConfig cfg, sp::HypothesisConfig hyp) {
    sp::MotionGate gate(cfg, hyp, 5, basin);
    sp::MotionGate::Decision d0 = gate.decide(fe, result(sp::FrontEndStatus::initialising));
    gate.guesses(d0, sp::Pose::Identity(), sp::Pose::Identity(), 0);
    sp::MappingResult r0;
    gate.observe(d0, sp::Pose::Identity(), r0);
    sp::MotionGate::Decision d = gate.decide(fe, tracked(motion(0.3, 0)));
    return gate.guesses(d, motion(0.3, 0), sp::Pose::Identity(), 1);
  };
  // An arc of length s turning by yaw_deg: its chord, at half the turn.
  const auto arc = [](double s, double yaw_deg) {
    const double theta = yaw_deg * M_PI / 180;
    sp::Pose T = motion(0, yaw_deg);
    const double chord = s * std::sin(theta / 2) / (theta / 2);
    T.translation() = chord * Eigen::Vector3d(std::cos(theta / 2), std::sin(theta / 2), 0);
    return T;
  };
  ScriptedFrontEnd front_end;
  sp::MappingGuesses g = first_guesses(front_end, {}, {});
  EXPECT_TRUE(g.wide);
  EXPECT_TRUE(g.on_common_points);
  // 25 m/s x 0.5 s = 12.5 m in steps of 2 m; yaw in steps of 11.4 deg, each covering 5.7 either side, up to
  // 45 deg/s x 0.5 s = 22.5 deg, and up to 8 m/s^2 x 0.25 s^2 / s (rad) laterally: 5 turns at 2-6 m
  // (57, 29, 19 deg), 3 at 8-14 m (14, 11, 9.5, 8.2 deg).
  ASSERT_EQ(g.others.size(), 3u * 5u + 4u * 3u);
  for (int k = 1; k <= 7; ++k) EXPECT_TRUE(holds(g.others, motion(2.0 * k, 0))) << k;
  for (double yaw : {-11.4, 11.4}) EXPECT_TRUE(holds(g.others, arc(14, yaw))) << yaw;
  for (double yaw : {-22.8, 22.8}) {
    EXPECT_TRUE(holds(g.others, arc(6, yaw))) << yaw;
    EXPECT_FALSE(holds(g.others, arc(8, yaw))) << yaw;  // 22.8 deg over 8 m in 0.5 s: 11 m/s^2 laterally
  }
  for (const sp::Pose& T : g.others) EXPECT_LE(sp::pose_gap(sp::Pose::Identity(), T).degrees, 22.8 + 1e-6);
  sp::HypothesisConfig straight;
  straight.first_motion_yaw_rate_deg = 0;
  g = first_guesses(front_end, {}, straight);
  ASSERT_EQ(g.others.size(), 7u);
  for (int k = 1; k <= 7; ++k) EXPECT_TRUE(holds(g.others, motion(2.0 * k, 0))) << k;
  sp::MotionGateConfig off;
  off.enabled = false;
  EXPECT_TRUE(first_guesses(front_end, off, {}).others.empty());
  sp::HypothesisConfig none;
  none.first_motion_speed = 0;
  EXPECT_TRUE(first_guesses(front_end, {}, none).others.empty());
}

// A front-end that starts from its own last estimate (A-LOAM) is asked for its step again from the
// prediction when it deviates beyond the noise; the map gets that refit as one more guess.
TEST(MotionGate, ADeviatingFrontEndIsRefittedFromThePrediction) {
  GateRun run(5);
  const sp::Pose step = motion(3.0, 0.5);
  run.cruise(step);
  run.front_end.refit = tracked(step * motion(0.05, 0));
  sp::MappingGuesses g;
  sp::MotionGate::Decision d = run.frame(tracked(step * motion(-0.2, 0)), nullptr, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::second_guess);
  EXPECT_FALSE(g.on_common_points);  // a map of many scans: the truncated costs rank the guesses
  EXPECT_EQ(run.front_end.refits, 1);
  ASSERT_TRUE(d.refit.has_value());
  EXPECT_EQ(d.guess_names, (std::vector<std::string>{"front-end", "prediction", "refit", "prediction", "refit",
                                                      "straight"}));
  ASSERT_EQ(g.others.size(), 2u);
  d = run.frame(tracked(step * motion(-1.0, 0)), &step, false, &g);  // beyond the bound: widened with it
  EXPECT_EQ(d.record.decision, sp::GateDecision::uncertain);
  EXPECT_TRUE(g.wide);
  // Widened, the guesses reach beyond each other's basins, and what lies ahead of the map under the longer
  // one would count against it in the truncated cost: ranked on their common points
  // (HypothesisConfig::rank_on_common_points).
  EXPECT_TRUE(g.on_common_points);
  EXPECT_NE(std::find(d.guess_names.begin(), d.guess_names.end(), "refit"), d.guess_names.end());
  d = run.frame(tracked(step));  // agreeing: no refit
  EXPECT_EQ(run.front_end.refits, 2);
}

// rank_on_common_points off: a widened frame's guesses go back to the truncated cost (the first motion's
// stay on their common points).
TEST(MotionGate, RankingOnCommonPointsCanBeSwitchedOff) {
  EXPECT_TRUE(sp::HypothesisConfig{}.rank_on_common_points);
  sp::HypothesisConfig by_cost;
  by_cost.rank_on_common_points = false;
  GateRun run(5, {}, by_cost);
  const sp::Pose step = motion(3.0, 0.5);
  sp::MappingGuesses g;
  run.frame(result(sp::FrontEndStatus::initialising));
  run.frame(tracked(step), nullptr, false, &g);
  EXPECT_TRUE(g.wide && g.on_common_points);  // the first motion
  for (int i = 0; i < 2; ++i) run.frame(tracked(step));
  const sp::MotionGate::Decision d = run.frame(tracked(step * motion(-1.0, 0)), &step, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::uncertain);
  EXPECT_TRUE(g.wide);
  EXPECT_FALSE(g.on_common_points);
}

TEST(MotionGate, TheKinematicBoundGrowsWithTheSquareOfTheStepTime) {
  EXPECT_NEAR(sp::MotionGate({}, {}, 1).kinematic_bound_m(), 0.3, 1e-12);  // 8 x 0.1^2 = 0.08 < 3 x 0.1 m
  EXPECT_NEAR(sp::MotionGate({}, {}, 3).kinematic_bound_m(), 0.72, 1e-12);
  EXPECT_NEAR(sp::MotionGate({}, {}, 5).kinematic_bound_m(), 2.0, 1e-12);
  EXPECT_NEAR(sp::MotionGate({}, {}, 20).step_time_s(), 2.0, 1e-12);
}

TEST(MotionGate, AMotionACarCannotReachIsHeldToTheTrustedPrediction) {
  // A highway: 2.4 m a frame; the matcher says 0.2 m (guard rails that run with the car).
  GateRun run(1);
  const sp::Pose step = motion(2.4, 0.1);
  run.cruise(step);
  sp::MappingGuesses g;
  const sp::FrontEndResult wrong = tracked(motion(0.2, 0.1));
  sp::MotionGate::Decision d = run.frame(wrong, nullptr, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::held);
  EXPECT_TRUE(d.record.fallback());
  EXPECT_TRUE(same(d.T_last_curr, step));
  EXPECT_NE(d.record.why.find("2.2"), std::string::npos);
  EXPECT_TRUE(g.wide);
  EXPECT_FALSE(holds(g.others, run.T_w_last * step.inverse() * wrong.T_last_curr()));  // not offered: a corridor
  EXPECT_EQ(d.guess_names[0], "prediction");
  // Held frames keep the prediction trusted; after a poor fit the map decides with the refused motion too.
  run.frame(tracked(step), nullptr, true);
  d = run.frame(wrong, nullptr, false, &g);
  EXPECT_FALSE(d.record.trusted);  // the poor fit: the last motion may be the wrong one
  EXPECT_EQ(d.record.decision, sp::GateDecision::uncertain);
  // At delta 5 (2 m): a step 2.2 m longer than the last is held, one 1.2 m longer is only uncertain.
  GateRun far(5);
  far.cruise(motion(9.8, 1));
  EXPECT_EQ(far.gate.decide(far.front_end, tracked(motion(12.0, 1))).record.decision, sp::GateDecision::held);
  EXPECT_EQ(far.gate.decide(far.front_end, tracked(motion(11.0, 1))).record.decision, sp::GateDecision::uncertain);
}

// KISS-ICP's adaptive threshold: the bound is deviation_sigmas x the RMS deviation of the refined motions from
// their predictions, never below deviation_sigmas x the noise.
TEST(MotionGate, TheDeviationBoundLearnsHowWellConstantVelocityPredicts) {
  sp::MotionGateConfig constant_velocity;
  constant_velocity.predict_acceleration = false;
  GateRun run(10, constant_velocity);
  GateRun accelerating(10);  // the default prediction keeps the speed change
  accelerating.frame(result(sp::FrontEndStatus::initialising));
  accelerating.frame(tracked(motion(10.0, 0)));
  run.frame(result(sp::FrontEndStatus::initialising));
  run.frame(tracked(motion(10.0, 0)));
  EXPECT_NEAR(run.gate.deviation_bound().metres, 0.3, 1e-12);
  EXPECT_NEAR(run.gate.deviation_bound().degrees, 1.5, 1e-12);
  // The map refines each step 1 m and 2 deg off the prediction (a car speeding up and turning at delta 10).
  double x = 10.0, yaw = 0;
  for (int i = 0; i < 8; ++i) {
    x += 1.0, yaw += 2.0;
    const sp::Pose refined = motion(x, yaw);
    run.frame(tracked(refined), &refined);
    accelerating.frame(tracked(refined), &refined);
  }
  // Its deviations: the first speed change alone (1 m), then none (the lengths' change is extrapolated).
  EXPECT_LT(accelerating.gate.deviation_bound().metres, 3.0 * 1.2 / std::sqrt(7.0));
  EXPECT_NEAR(accelerating.gate.deviation_bound().degrees, 6.0, 1e-6);  // it turns as the last motion did
  const sp::PoseGap bound = run.gate.deviation_bound();
  EXPECT_NEAR(bound.degrees, 6.0, 1e-6);  // 3 x 2 deg
  EXPECT_GT(bound.metres, 3.0 * 0.99);    // 3 x ~1 m (the translation in the rotated frame: a little over)
  EXPECT_LT(bound.metres, 3.0 * 1.2);
  EXPECT_NEAR(run.gate.kinematic_bound_m(), 8.0, 1e-9);  // 8 m/s^2 x 1 s^2 > the bound
}

// The deviation bound stops at the map's fine basin: a guess farther off than the fine rounds' neighbour
// radius cannot be pulled onto its surfaces, however poorly constant velocity predicts.
TEST(MotionGate, TheDeviationBoundStopsAtTheMapsFineBasin) {
  const sp::PoseGap basin = sp::fine_basin(sp::MappingConfig{});
  EXPECT_NEAR(basin.metres, 1.0, 1e-12);                   // sqrt(max_neighbour_dist_sq 1 m^2)
  EXPECT_NEAR(basin.degrees, 0.1 * 180 / M_PI, 1e-9);      // 1 m at the 10 m lever
  sp::MotionGateConfig constant_velocity;
  constant_velocity.predict_acceleration = false;
  GateRun run(10, constant_velocity, {}, basin);
  run.frame(result(sp::FrontEndStatus::initialising));
  run.frame(tracked(motion(10.0, 0)));
  double x = 10.0, yaw = 0;
  for (int i = 0; i < 8; ++i) {
    x += 1.0, yaw += 2.0;
    const sp::Pose refined = motion(x, yaw);
    run.frame(tracked(refined), &refined);
  }
  EXPECT_NEAR(run.gate.deviation_bound().metres, 1.0, 1e-9);  // 3 x 1 m learnt, capped
  EXPECT_NEAR(run.gate.deviation_bound().degrees, basin.degrees, 1e-9);
  // The noise floor wins over a smaller cap.
  EXPECT_NEAR(sp::MotionGate({}, {}, 1, {0.1, 0.2}).deviation_bound().metres, 0.3, 1e-12);
}

TEST(MotionGate, ARefusalStandsInWithThePredictionWidenedAndIsNotTrusted) {
  GateRun run(1);
  const sp::Pose step = motion(1.0, 0.5);
  run.cruise(step);
  sp::FrontEndResult refused = result(sp::FrontEndStatus::refused);
  refused.reason = "matcher: too_few_inliers";
  refused.alternatives.push_back(motion(1.1, 0.5));  // its fallback step's (A-LOAM)
  sp::MappingGuesses g;
  sp::MotionGate::Decision d = run.frame(refused, nullptr, false, &g);
  EXPECT_EQ(d.record.decision, sp::GateDecision::refused);
  EXPECT_EQ(d.record.why, "matcher: too_few_inliers");
  EXPECT_TRUE(same(d.T_last_curr, step));
  EXPECT_TRUE(g.wide);
  EXPECT_EQ(d.guess_names, (std::vector<std::string>{"prediction", "alternative", "straight"}));
  // Not trusted next: a motion beyond the kinematic bound is uncertain, not held.
  d = run.frame(tracked(motion(3.0, 0.5)));
  EXPECT_FALSE(d.record.trusted);
  EXPECT_EQ(d.record.decision, sp::GateDecision::uncertain);
}

TEST(MotionGate, AnAmbiguousPairIsPlacedNearATrustedPrediction) {
  GateRun run(1);
  const sp::Pose step = motion(2.0, 0.2);
  run.cruise(step);
  const sp::FrontEndResult ambiguous = result(sp::FrontEndStatus::ambiguous);
  run.front_end.refit = tracked(step * motion(0.1, 0));
  sp::MotionGate::Decision d = run.gate.decide(run.front_end, ambiguous);
  EXPECT_EQ(d.record.decision, sp::GateDecision::placed_by_prior);
  EXPECT_TRUE(same(d.T_last_curr, step * motion(0.1, 0)));
  EXPECT_FALSE(d.record.fallback());
  run.front_end.refit = tracked(step * motion(1.0, 0));  // beyond the bound: the prediction stands in
  d = run.gate.decide(run.front_end, ambiguous);
  EXPECT_EQ(d.record.decision, sp::GateDecision::held);
  EXPECT_TRUE(same(d.T_last_curr, step));
  run.front_end.refit = result(sp::FrontEndStatus::refused);
  EXPECT_EQ(run.gate.decide(run.front_end, ambiguous).record.decision, sp::GateDecision::held);
  EXPECT_EQ(run.front_end.refits, 3);
  GateRun fresh(1);  // nothing trusted yet: no refit, and the pair is refused
  fresh.frame(result(sp::FrontEndStatus::initialising));
  EXPECT_EQ(fresh.gate.decide(fresh.front_end, ambiguous).record.decision, sp::GateDecision::refused);
  EXPECT_EQ(fresh.front_end.refits, 0);
}

TEST(MotionGate, ZeroMotionOnlyWhenTheCarCanStopWithinAStep) {
  // 6 m a step at delta 5 (12 m/s): stopping within 0.5 s needs 24 m/s^2, beyond the 8 m/s^2 bound.
  GateRun run(5);
  run.cruise(motion(6.0, 0.5));
  sp::MappingGuesses g;
  run.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g);
  EXPECT_TRUE(g.wide);
  EXPECT_EQ(g.others.size(), 1u);  // the constant translation only
  // 1.5 m a step at delta 5 (3 m/s): a stop is possible; at delta 1 1.5 m a step is not.
  GateRun slow(5), fast(1);
  slow.cruise(motion(1.5, 0.5));
  fast.cruise(motion(1.5, 0.5));
  const sp::Pose last_slow = slow.T_w_last, last_fast = fast.T_w_last;
  slow.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g);
  EXPECT_TRUE(holds(g.others, last_slow));
  fast.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g);
  EXPECT_FALSE(holds(g.others, last_fast));
}

// Delta 10 (1 s): a car leaving a bend while speeding up, 5 then 8 m a step turning 20 deg each; the
// matcher refuses the next pair. With a constant-velocity prediction (gate.predict_acceleration off) that
// stands in; the map also scores the length changed as over the last two motions (11 m), turning as the
// last motion did and along the heading without a turn.
TEST(MotionGate, ARefusalAlsoScoresASpeedChangeAndTheTurnsEnd) {
  sp::MotionGateConfig constant_velocity;
  constant_velocity.predict_acceleration = false;
  GateRun run(10, constant_velocity);
  run.frame(result(sp::FrontEndStatus::initialising));
  run.frame(tracked(motion(5.0, -20)));
  run.frame(tracked(motion(8.0, -20)));
  sp::MappingGuesses g;
  const sp::Pose T_w_last = run.T_w_last;
  const sp::MotionGate::Decision d = run.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g);
  EXPECT_TRUE(same(d.T_last_curr, motion(8.0, -20)));
  EXPECT_TRUE(g.wide);
  // The last length along the heading is the constant translation already (motion() translates along x).
  EXPECT_EQ(d.guess_names, (std::vector<std::string>{"prediction", "straight", "accelerating", "ahead", "zero"}));
  EXPECT_TRUE(holds(g.others, T_w_last * motion(11.0, -20)));
  EXPECT_TRUE(holds(g.others, T_w_last * motion(11.0, 0)));
  // Only where the front-end measured nothing, and only with two motions to extrapolate from.
  GateRun measured(10, constant_velocity);
  measured.frame(result(sp::FrontEndStatus::initialising));
  measured.frame(tracked(motion(5.0, -20)));
  measured.frame(tracked(motion(8.0, -20)));
  const sp::Pose T_w_before = measured.T_w_last;
  const sp::MotionGate::Decision m = measured.frame(tracked(motion(9.0, -15)), nullptr, false, &g);
  EXPECT_EQ(m.record.decision, sp::GateDecision::uncertain);
  EXPECT_FALSE(holds(g.others, T_w_before * motion(11.0, 0)));
  EXPECT_EQ(std::count(m.guess_names.begin(), m.guess_names.end(), "ahead"), 0);
  GateRun once(10);
  once.frame(result(sp::FrontEndStatus::initialising));
  once.frame(tracked(motion(5.0, -20)));
  EXPECT_EQ(once.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g).guess_names,
            (std::vector<std::string>{"prediction", "straight", "zero"}));
  sp::HypothesisConfig off;
  off.constant_acceleration = false;
  GateRun without(10, constant_velocity, off);
  without.frame(result(sp::FrontEndStatus::initialising));
  without.frame(tracked(motion(5.0, -20)));
  without.frame(tracked(motion(8.0, -20)));
  EXPECT_EQ(without.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g).guess_names,
            (std::vector<std::string>{"prediction", "straight", "zero"}));
}

// The same car with the default prediction: 5 then 8 m a step predict 11 m, turning as the last motion did
// (1.5 m/s^2 changes a 1 s step by 1.5 m, beyond the map's 1 m fine basin); constant velocity is then one of
// the refusal's guesses ("steady"). A change within the deviation bound (0.3 m: 3 x gate.noise_m until more
// is learnt) may be the estimates' own: constant velocity predicts.
TEST(MotionGate, ThePredictionKeepsASpeedChangeBeyondTheDeviationBound) {
  GateRun run(10);
  run.frame(result(sp::FrontEndStatus::initialising));
  run.frame(tracked(motion(5.0, -20)));
  EXPECT_TRUE(same(run.gate.T_pred(), motion(5.0, -20)));  // one motion: nothing to extrapolate
  run.frame(tracked(motion(8.0, -20)));
  EXPECT_TRUE(same(run.gate.T_pred(), motion(11.0, -20)));
  sp::MappingGuesses g;
  const sp::Pose T_w_last = run.T_w_last;
  const sp::MotionGate::Decision d = run.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g);
  EXPECT_TRUE(same(d.T_last_curr, motion(11.0, -20)));
  EXPECT_EQ(d.guess_names, (std::vector<std::string>{"prediction", "straight", "steady", "ahead", "zero"}));
  EXPECT_TRUE(holds(g.others, T_w_last * motion(8.0, -20)));
  EXPECT_TRUE(holds(g.others, T_w_last * motion(8.0, 0)));
  // A measured motion is checked against the accelerated prediction: 11.05 m is accepted, 8 m is not.
  GateRun again(10);
  again.frame(result(sp::FrontEndStatus::initialising));
  again.frame(tracked(motion(5.0, -20)));
  again.frame(tracked(motion(8.0, -20)));
  EXPECT_EQ(again.gate.decide(again.front_end, tracked(motion(11.05, -20))).record.decision,
            sp::GateDecision::accepted);
  EXPECT_NEAR(again.gate.decide(again.front_end, tracked(motion(8.0, -20))).record.deviation.metres, 3.0, 1e-9);
  // 8.0 then 8.25 m: within the bound, so the prediction is the last motion; 8.0 then 8.35 m is not.
  for (const double second : {8.25, 8.35}) {
    GateRun steady(10);
    steady.frame(result(sp::FrontEndStatus::initialising));
    steady.frame(tracked(motion(8.0, -2)));
    steady.frame(tracked(motion(second, -2)));
    EXPECT_NEAR(steady.gate.T_pred().translation().norm(), second < 8.3 ? second : 2 * second - 8.0, 1e-9);
  }
}

// Zero motion needs a car that stops within the step and within the map's fine basin of where it was: at
// delta 10 (1 s, 8 m/s^2) a car at 3 m/s brakes to a stop in 0.56 m, one at 7 m/s could stop within the
// second too but moves 3.1 m doing so, so zero motion is no guess for it.
TEST(MotionGate, ZeroMotionOnlyWhenABrakingCarStopsWithinTheBasin) {
  const sp::PoseGap basin{1.0, 5.7};
  for (const double length : {3.0, 7.0}) {
    GateRun run(10, {}, {}, basin);
    run.cruise(motion(length, 0));
    const sp::Pose T_w_last = run.T_w_last;
    sp::MappingGuesses g;
    const sp::MotionGate::Decision d = run.frame(result(sp::FrontEndStatus::refused), nullptr, false, &g);
    EXPECT_EQ(holds(g.others, T_w_last), length < 4.0) << length << " m a step";
    EXPECT_EQ(std::count(d.guess_names.begin(), d.guess_names.end(), "zero"), length < 4.0 ? 1 : 0);
  }
}

TEST(MotionGate, APoorFitOrAnUnmappedScanWidensTheNextFrameAndDropsTrust) {
  GateRun run(1);
  const sp::Pose step = motion(1.0, 0);
  run.cruise(step);
  run.frame(tracked(step), nullptr, true);
  sp::MappingGuesses g;
  sp::MotionGate::Decision d = run.frame(tracked(step), nullptr, false, &g);
  EXPECT_TRUE(g.wide);
  EXPECT_FALSE(d.record.trusted);
  EXPECT_EQ(d.record.decision, sp::GateDecision::accepted);
  run.frame(tracked(step));
  EXPECT_TRUE(run.gate.decide(run.front_end, tracked(step)).record.trusted);
  run.gate.observe_unmapped(run.T_w_last, run.gate.predict(run.T_w_last));  // a degenerate scan
  EXPECT_FALSE(run.gate.decide(run.front_end, tracked(step)).record.trusted);
  EXPECT_TRUE(same(run.gate.T_pred(), step));  // its predicted pose keeps the motion
}

// Both plane leaves shrink as 1 / frames down to min_plane_leaf, rounds grow by one a skipped frame:
// continuous in the step, the same for every front-end.
TEST(MappingForStep, TheMapSettingsFollowTheStepTime) {
  sp::MappingConfig cfg;
  ASSERT_DOUBLE_EQ(cfg.plane_leaf, 0.8);
  ASSERT_DOUBLE_EQ(cfg.map_plane_leaf, 0.5);
  ASSERT_DOUBLE_EQ(cfg.min_plane_leaf, 0.3);
  const sp::MappingConfig d1 = sp::for_step(cfg, 1), d2 = sp::for_step(cfg, 2), d5 = sp::for_step(cfg, 5);
  EXPECT_DOUBLE_EQ(d1.plane_leaf, 0.8);
  EXPECT_DOUBLE_EQ(d1.map_plane_leaf, 0.5);
  EXPECT_EQ(d1.rounds, 2);
  EXPECT_NEAR(d2.plane_leaf, 0.4, 1e-12);
  EXPECT_NEAR(d2.map_plane_leaf, 0.3, 1e-12);  // 0.25 below the floor
  EXPECT_EQ(d2.rounds, 3);
  EXPECT_NEAR(sp::for_step(cfg, 1.6).plane_leaf, 0.5, 1e-12);
  EXPECT_NEAR(d5.plane_leaf, 0.3, 1e-12);
  EXPECT_EQ(d5.rounds, 6);
  EXPECT_NEAR(sp::for_step(cfg, 20).plane_leaf, 0.3, 1e-12);
  EXPECT_EQ(sp::for_step(cfg, 20).rounds, 21);
  for (double frames = 1; frames < 20; frames += 0.5) {  // never coarser with a longer step, no jumps
    const sp::MappingConfig a = sp::for_step(cfg, frames), b = sp::for_step(cfg, frames + 0.01);
    EXPECT_LE(b.plane_leaf, a.plane_leaf);
    EXPECT_LT(a.plane_leaf - b.plane_leaf, 0.01);
  }
  sp::MappingConfig aloam = cfg;  // A-LOAM's settings at every delta
  aloam.min_plane_leaf = aloam.plane_leaf;
  aloam.map_plane_leaf = 0;
  aloam.rounds_per_skipped_frame = 0;
  const sp::MappingConfig a5 = sp::for_step(aloam, 5);
  EXPECT_DOUBLE_EQ(a5.plane_leaf, 0.8);
  EXPECT_DOUBLE_EQ(a5.map_plane_leaf, 0.8);
  EXPECT_EQ(a5.rounds, 2);
}

TEST(PipelineFrontEndFactory, BuildsEachFrontEndByName) {
  const sp::LaserOdometryConfig loam;
  EXPECT_EQ(sp::make_front_end("loam", loam)->name(), "loam");
  EXPECT_EQ(sp::make_front_end("cv", loam)->name(), "cv");
  sp::StickyPillarsFrontEndConfig sticky;
  sticky.weights = std::string(SP_SOURCE_DIR) + "/models/stickypillars.safetensors";
  EXPECT_EQ(sp::make_front_end("stickypillars", loam, sticky)->name(), "stickypillars");
  try {
    sp::make_front_end("icp", loam);
    FAIL() << "icp is no front-end";
  } catch (const sp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'icp'"), std::string::npos);
  }
}

// The scan is split by azimuth for A-LOAM's azimuth rings or a front-end that reads the rings (StickyPillars'
// key-points), and not for the vertical-angle rings with a front-end that does not.
TEST(PipelineFrontEndFactory, TheScanIsSplitByAzimuthOnlyWhenSomethingReadsTheRings) {
  const sp::LaserOdometryConfig cfg;
  sp::StickyPillarsFrontEndConfig sp_cfg;
  sp_cfg.weights = std::string(SP_SOURCE_DIR) + "/models/stickypillars.safetensors";
  const auto loam = sp::make_front_end("loam", cfg), cv = sp::make_front_end("cv", cfg);
  const auto sticky = sp::make_front_end("stickypillars", cfg, sp_cfg);
  sp::FeatureConfig azimuth, vertical;
  vertical.ring_method = "vertical_angle";
  ASSERT_EQ(azimuth.ring_method, "azimuth");
  EXPECT_TRUE(sp::needs_azimuth_split(azimuth, *loam));
  EXPECT_FALSE(sp::needs_azimuth_split(vertical, *loam));
  EXPECT_FALSE(sp::needs_azimuth_split(vertical, *cv));
  EXPECT_TRUE(sp::needs_azimuth_split(vertical, *sticky));
  EXPECT_TRUE(sp::needs_azimuth_split(azimuth, *sticky));
}

// A key the gate or the map took over is an error that names where it went, never silently ignored.
TEST(PipelineConfigKeys, AnOldKeyNamesItsNewOne) {
  const auto error_of = [](const std::string& yaml) {
    sp::PipelineConfig cfg;
    try {
      sp::read_config_string(yaml, "old.yaml", cfg);
    } catch (const sp::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("stickypillars: {max_acceleration: 8}").find("gate.max_acceleration"), std::string::npos);
  EXPECT_NE(error_of("stickypillars: {mapping_rounds_per_skip: 1}").find("mapping.rounds_per_skipped_frame"),
            std::string::npos);
  EXPECT_NE(error_of("hypotheses: {max_deceleration: 8}").find("gate.max_acceleration"), std::string::npos);
  const std::string gone = error_of("prior_known_after: 2");
  EXPECT_NE(gone.find("old.yaml"), std::string::npos);
  EXPECT_NE(gone.find("'prior_known_after'"), std::string::npos);
  EXPECT_EQ(error_of("gate: {max_acceleration: 6, noise_m: 0.05}\nmapping: {min_plane_leaf: 0.4}"), "");
}
