// The pipeline's one gating policy (pipeline/gating.hpp) and the front-end factory's settings
// (pipeline/front_end_factory.hpp): which guesses the map decides among, and what each front-end maps with.
#include <gtest/gtest.h>

#include <string>

#include "common/error.hpp"
#include "pipeline/front_end_factory.hpp"
#include "pipeline/odometry_pipeline.hpp"
#include "pipeline/gating.hpp"
#include "pipeline/motion_model.hpp"

namespace {

sp::Pose motion(double x, double yaw_deg) {
  sp::Pose T = sp::Pose::Identity();
  T.translation() = Eigen::Vector3d(x, 0, 0);
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

bool holds(const std::vector<sp::Pose>& list, const sp::Pose& T) {
  for (const sp::Pose& P : list)
    if (!sp::pose_gap(P, T).exceeds(1e-9, 1e-9)) return true;
  return false;
}

// The last scan at (10, 0), last motion 1 m forward with a 2 deg turn; at delta 5 (policy()) a car can stop
// from 1 m a step (up to 2 m), so zero motion is one of the hypotheses.
struct Scene {
  static sp::GatingPolicy policy() {
    sp::GatingPolicy p;
    p.frame_skip = 5;
    return p;
  }
  sp::Pose T_w_last = motion(10, 0);
  sp::Pose T_last_curr = motion(1.0, 2.0);
  sp::Pose predicted() const { return T_w_last * T_last_curr; }
  sp::GuessInputs inputs(const sp::Pose& T_w_guess, const sp::FrontEndResult* fe, std::size_t mapped = 5) const {
    return {T_w_guess, T_w_last, T_last_curr, fe, false, mapped};
  }
};

}  // namespace

TEST(PipelineGating, NoGuessesBeforeTheMapHoldsAScan) {
  const Scene s;
  const sp::FrontEndResult fe;
  const sp::MappingGuesses g = sp::choose_guesses(Scene::policy(), s.inputs(s.predicted() * motion(5, 20), &fe, 0));
  EXPECT_TRUE(g.others.empty());
  EXPECT_TRUE(g.rescue.empty());
  EXPECT_FALSE(g.wide);
}

TEST(PipelineGating, AnAgreeingFrontEndKeepsOneGuessAndTheRestForRescue) {
  const Scene s;
  const sp::FrontEndResult fe;
  // 0.1 m off the prediction: within the uncertain gap (0.3 m, 1.5 deg).
  const sp::MappingGuesses g = sp::choose_guesses(Scene::policy(), s.inputs(s.predicted() * motion(0.1, 0), &fe));
  EXPECT_FALSE(g.wide);
  EXPECT_TRUE(g.others.empty());
  ASSERT_EQ(g.rescue.size(), 3u);  // constant velocity, constant translation, zero motion
  EXPECT_TRUE(holds(g.rescue, s.predicted()));
  EXPECT_TRUE(holds(g.rescue, s.T_w_last));
  sp::Pose straight = sp::Pose::Identity();
  straight.translation() = s.T_last_curr.translation();
  EXPECT_TRUE(holds(g.rescue, s.T_w_last * straight));
}

TEST(PipelineGating, TheSecondGuessAddsThePredictionOnceTwoScansAreMapped) {
  const Scene s;
  const sp::FrontEndResult fe;
  sp::GatingPolicy policy = Scene::policy();
  policy.second_guess = {true, 0.1, 0.3};
  const sp::Pose guess = s.predicted() * motion(0.2, 0);  // beyond the second-guess gap, within the uncertain one
  sp::MappingGuesses g = sp::choose_guesses(policy, s.inputs(guess, &fe));
  EXPECT_FALSE(g.wide);
  ASSERT_EQ(g.others.size(), 1u);
  EXPECT_TRUE(holds(g.others, s.predicted()));
  EXPECT_TRUE(sp::choose_guesses(policy, s.inputs(guess, &fe, 1)).others.empty());  // one scan mapped
  EXPECT_TRUE(sp::choose_guesses(policy, s.inputs(s.predicted() * motion(0.05, 0), &fe)).others.empty());
  policy.hypotheses.enabled = false;  // A-LOAM's single guess plus the second guess
  g = sp::choose_guesses(policy, s.inputs(guess, &fe));
  EXPECT_EQ(g.others.size(), 1u);
  EXPECT_TRUE(g.rescue.empty());
}

TEST(PipelineGating, AFallbackWidensEveryHypothesisWithTheRefusedMotion) {
  const Scene s;
  sp::FrontEndResult fe;
  fe.fallback = true;
  const sp::Pose refused = motion(4.0, -10.0);
  fe.alternatives.push_back(refused);
  sp::GatingPolicy policy = Scene::policy();
  policy.second_guess = {true, 0.1, 0.3};
  const sp::MappingGuesses g = sp::choose_guesses(policy, s.inputs(s.predicted(), &fe));
  EXPECT_TRUE(g.wide);
  // The prediction equals guess 0 (the fallback's pose) and is dropped as a duplicate; the second guess does not
  // add it back when the guesses are widened.
  ASSERT_EQ(g.others.size(), 3u);
  EXPECT_FALSE(holds(g.others, s.predicted()));
  EXPECT_TRUE(holds(g.others, s.T_w_last * refused));
  EXPECT_TRUE(holds(g.others, s.T_w_last));
  EXPECT_TRUE(g.rescue.empty());
}

TEST(PipelineGating, APoorFitOrADisagreementMakesTheGuessUncertain) {
  const Scene s;
  const sp::FrontEndResult fe;
  sp::GuessInputs in = s.inputs(s.predicted(), &fe);
  EXPECT_FALSE(sp::choose_guesses(Scene::policy(), in).wide);
  in.last_poor_fit = true;
  EXPECT_TRUE(sp::choose_guesses(Scene::policy(), in).wide);
  EXPECT_TRUE(sp::choose_guesses(Scene::policy(), s.inputs(s.predicted() * motion(0, 4.0), &fe)).wide);
}

// With one scan mapped the motion model has measured nothing: its "prediction" is the identity, so a front-end
// pose far from it is not uncertain (the highway's first step at 1.3 m was widened to the zero motion, which
// the map preferred). A fallback still widens, and the identity stays a rescue.
TEST(PipelineGating, TheFirstStepIsNotUncertainForDisagreeingWithAnUnmeasuredPrediction) {
  sp::GuessInputs in{motion(1.3, 0.5), sp::Pose::Identity(), sp::Pose::Identity(), nullptr, false, 1};
  const sp::FrontEndResult agreeing;
  in.front_end = &agreeing;
  sp::MappingGuesses g = sp::choose_guesses(Scene::policy(), in);
  EXPECT_FALSE(g.wide);
  EXPECT_TRUE(g.others.empty());
  EXPECT_TRUE(holds(g.rescue, sp::Pose::Identity()));
  in.mapped_frames = 2;  // the same gap once a motion was measured
  EXPECT_TRUE(sp::choose_guesses(Scene::policy(), in).wide);
  in.mapped_frames = 1;
  sp::FrontEndResult fell_back;
  fell_back.fallback = true;
  in.front_end = &fell_back;
  g = sp::choose_guesses(Scene::policy(), in);
  EXPECT_TRUE(g.wide);
  EXPECT_TRUE(holds(g.others, sp::Pose::Identity()));
}

// The uncertain gap is at least what the motion changes by in one processed step at the configured
// accelerations: at delta 5 (0.5 s) 4 m/s^2 x 0.25 s^2 = 1 m and 12 deg/s^2 x 0.25 s^2 = 3 deg; at delta 1
// the configured 0.3 m / 1.5 deg.
TEST(PipelineGating, TheUncertainGapGrowsWithTheStepTime) {
  const Scene s;
  const sp::FrontEndResult fe;
  sp::GatingPolicy delta1 = Scene::policy(), delta5 = Scene::policy();
  delta1.frame_skip = 1;
  auto wide = [&](const sp::GatingPolicy& p, const sp::Pose& off) {
    return sp::choose_guesses(p, s.inputs(s.predicted() * off, &fe)).wide;
  };
  for (const sp::Pose& off : {motion(0.6, 0), motion(0, 2.0)}) {
    EXPECT_TRUE(wide(delta1, off));
    EXPECT_FALSE(wide(delta5, off));
  }
  EXPECT_FALSE(wide(delta1, motion(0.25, 1.0)));
  EXPECT_TRUE(wide(delta5, motion(1.1, 0)));
  EXPECT_TRUE(wide(delta5, motion(0, 3.5)));
  sp::GatingPolicy delta10 = delta5;  // the gaps stop growing at 0.5 s: delta 10 keeps delta 5's
  delta10.frame_skip = 10;
  EXPECT_FALSE(wide(delta10, motion(0.9, 2.5)));
  EXPECT_TRUE(wide(delta10, motion(1.1, 0)));
  EXPECT_TRUE(wide(delta10, motion(0, 3.5)));
  delta5.hypotheses.uncertain_acceleration = 0;  // the delta-1 gaps at every delta
  delta5.hypotheses.uncertain_angular_acceleration = 0;
  EXPECT_TRUE(wide(delta5, motion(0.6, 0)));
  EXPECT_TRUE(wide(delta5, motion(0, 2.0)));
}

TEST(PipelineGating, ZeroMotionOnlyWhenTheCarCanStopWithinAStep) {
  Scene s;
  sp::FrontEndResult fe;
  fe.fallback = true;
  // 6 m a step at delta 5 (12 m/s): stopping within 0.5 s needs 24 m/s^2, beyond the 8 m/s^2 bound.
  s.T_last_curr = motion(6.0, 0.5);
  sp::MappingGuesses g = sp::choose_guesses(Scene::policy(), s.inputs(s.predicted(), &fe));
  EXPECT_TRUE(g.wide);
  EXPECT_FALSE(holds(g.others, s.T_w_last));
  EXPECT_EQ(g.others.size(), 1u);  // the constant translation only
  // 1.5 m a step at delta 5 (3 m/s): a stop is possible, and at delta 1 1.5 m a step is not.
  s.T_last_curr = motion(1.5, 0.5);
  EXPECT_TRUE(holds(sp::choose_guesses(Scene::policy(), s.inputs(s.predicted(), &fe)).others, s.T_w_last));
  sp::GatingPolicy delta1 = Scene::policy();
  delta1.frame_skip = 1;
  EXPECT_FALSE(holds(sp::choose_guesses(delta1, s.inputs(s.predicted(), &fe)).others, s.T_w_last));
}

// The kinematic gate at 10 Hz with 8 m/s^2 and a 0.3 m floor: 0.3 m at delta 1, 0.72 m at delta 3, 2 m at
// delta 5.
namespace {
sp::GatingPolicy kinematic_policy(std::size_t skip) {
  sp::GatingPolicy p;
  p.frame_skip = skip;
  p.kinematics = {true, 8.0, 0.3};
  return p;
}
sp::FrontEndResult tracked(const sp::Pose& T) {
  sp::FrontEndResult fe = sp::FrontEndResult::from_motion(T);
  fe.status = sp::FrontEndStatus::tracked;
  return fe;
}
}  // namespace

TEST(PipelineGating, TheKinematicBoundGrowsWithTheSquareOfTheStepTime) {
  EXPECT_NEAR(sp::max_step_change(kinematic_policy(1)), 0.3, 1e-12);  // 8 x 0.1^2 = 0.08 < the floor
  EXPECT_NEAR(sp::max_step_change(kinematic_policy(3)), 0.72, 1e-12);
  EXPECT_NEAR(sp::max_step_change(kinematic_policy(5)), 2.0, 1e-12);
}

TEST(PipelineGating, AMotionACarCannotReachIsRefusedForThePrediction) {
  // A highway: 2.4 m a frame; the matcher says 0.2 m (guard rails that run with the car).
  const sp::Pose last = motion(2.4, 0.1);
  const sp::FrontEndResult fe = tracked(motion(0.2, 0.1));
  const sp::FrontEndResult gated = sp::gate_kinematics(kinematic_policy(1), fe, last, false);
  EXPECT_TRUE(gated.fallback);
  EXPECT_EQ(gated.status, sp::FrontEndStatus::tracked);
  EXPECT_LT(sp::pose_gap(gated.T_last_curr(), last).metres, 1e-12);
  EXPECT_TRUE(gated.alternatives.empty());  // the map is not offered it: it cannot tell in a corridor
  EXPECT_NE(gated.fallback_reason.find("2.2"), std::string::npos);
  // After a poor fit the last motion may be the wrong one: the map decides with the refused motion.
  const sp::FrontEndResult poor = sp::gate_kinematics(kinematic_policy(1), fe, last, true);
  EXPECT_TRUE(poor.fallback);
  ASSERT_EQ(poor.alternatives.size(), 1u);
  EXPECT_TRUE(holds(poor.alternatives, fe.T_last_curr()));
  // At delta 5 (2 m): a step 2.2 m longer than the last is refused, one 1.2 m longer kept.
  EXPECT_TRUE(sp::gate_kinematics(kinematic_policy(5), tracked(motion(12.0, 1)), motion(9.8, 1), false).fallback);
  const sp::FrontEndResult reachable =
      sp::gate_kinematics(kinematic_policy(5), tracked(motion(11.0, 1)), motion(9.8, 1), false);
  EXPECT_FALSE(reachable.fallback);
  EXPECT_LT(sp::pose_gap(reachable.T_last_curr(), motion(11.0, 1)).metres, 1e-12);
}

TEST(PipelineGating, TheKinematicGateKeepsReachableMotionsAndDropsUnreachableAlternatives) {
  const sp::Pose last = motion(1.0, 0);
  // 0.25 m off: kept, rotation free (the gate is on translation).
  const sp::FrontEndResult near = sp::gate_kinematics(kinematic_policy(1), tracked(motion(1.25, 3)), last, false);
  EXPECT_FALSE(near.fallback);
  EXPECT_LT(sp::pose_gap(near.T_last_curr(), motion(1.25, 3)).metres, 1e-12);
  // A front-end fallback keeps its pose; of its refused motions only the reachable one stays.
  sp::FrontEndResult fb = tracked(last);
  fb.fallback = true;
  fb.alternatives = {motion(1.2, 0), motion(3.0, 0)};
  const sp::FrontEndResult gated = sp::gate_kinematics(kinematic_policy(1), fb, last, false);
  EXPECT_TRUE(gated.fallback);
  ASSERT_EQ(gated.alternatives.size(), 1u);
  EXPECT_TRUE(holds(gated.alternatives, motion(1.2, 0)));
  // Off, or initialising: unchanged.
  sp::GatingPolicy off = kinematic_policy(1);
  off.kinematics.enabled = false;
  EXPECT_FALSE(sp::gate_kinematics(off, tracked(motion(0.2, 0)), motion(2.4, 0), false).fallback);
  sp::FrontEndResult init = sp::FrontEndResult::from_motion(motion(0.2, 0));
  EXPECT_FALSE(sp::gate_kinematics(kinematic_policy(1), init, motion(2.4, 0), false).fallback);
}

TEST(PipelineMotionModel, PriorIsTheLastRefinedMotion) {
  sp::MotionModel model;
  EXPECT_FALSE(model.prior().known);
  EXPECT_TRUE(model.prior().T_last_curr.isApprox(sp::Pose::Identity()));
  const sp::Pose T_w_last = motion(3, 30), step = motion(1.2, -4);
  model.observe(T_w_last, T_w_last * step);
  EXPECT_TRUE(model.prior().known);
  EXPECT_LT(sp::pose_gap(model.T_last_curr(), step).metres, 1e-12);
  EXPECT_LT(sp::pose_gap(model.predict(T_w_last * step), T_w_last * step * step).metres, 1e-12);
}

// The pipeline's default (prior_known_after 2): the first refined motion predicts but does not gate yet.
TEST(PipelineMotionModel, ThePriorIsKnownAfterTheConfiguredMotions) {
  sp::MotionModel model(sp::PipelineConfig{}.prior_known_after);
  ASSERT_EQ(sp::PipelineConfig{}.prior_known_after, 2);
  const sp::Pose T_w0 = motion(0, 0), step = motion(3.0, 1);
  model.observe(T_w0, T_w0 * step);
  EXPECT_FALSE(model.prior().known);
  EXPECT_LT(sp::pose_gap(model.T_last_curr(), step).metres, 1e-12);  // predicts with it all the same
  model.observe(T_w0 * step, T_w0 * step * step);
  EXPECT_TRUE(model.prior().known);
}

TEST(PipelineFrontEndFactory, EachFrontEndGetsItsMappingAndGating) {
  sp::PipelineConfig cfg;
  cfg.mapping.plane_leaf = 0.8;
  cfg.mapping.rounds = 2;
  cfg.frontend = "loam";
  sp::FrontEndSetup loam = sp::make_front_end(cfg, 5);
  EXPECT_EQ(loam.front_end->name(), "loam");
  EXPECT_DOUBLE_EQ(loam.mapping.plane_leaf, 0.8);
  EXPECT_EQ(loam.mapping.rounds, 2);
  EXPECT_FALSE(loam.gating.second_guess.enabled);
  EXPECT_EQ(loam.gating.frame_skip, 5u);

  cfg.frontend = "stickypillars";
  cfg.stickypillars.weights = std::string(SP_SOURCE_DIR) + "/models/stickypillars.safetensors";
  sp::FrontEndSetup sticky = sp::make_front_end(cfg, 5);
  EXPECT_EQ(sticky.front_end->name(), "stickypillars");
  EXPECT_DOUBLE_EQ(sticky.mapping.plane_leaf, cfg.stickypillars.mapping_plane_leaf_skipping);  // delta 5
  EXPECT_DOUBLE_EQ(sp::make_front_end(cfg, 1).mapping.plane_leaf, cfg.stickypillars.mapping_plane_leaf);
  EXPECT_NE(cfg.stickypillars.mapping_plane_leaf, cfg.stickypillars.mapping_plane_leaf_skipping);
  // From mapping_far_skip (6) on, the far leaf; delta 5 is still the near one.
  EXPECT_NE(cfg.stickypillars.mapping_plane_leaf_skipping, cfg.stickypillars.mapping_plane_leaf_far_skipping);
  EXPECT_DOUBLE_EQ(sp::make_front_end(cfg, 6).mapping.plane_leaf, cfg.stickypillars.mapping_plane_leaf_far_skipping);
  EXPECT_DOUBLE_EQ(sp::make_front_end(cfg, 10).mapping.plane_leaf, cfg.stickypillars.mapping_plane_leaf_far_skipping);
  EXPECT_DOUBLE_EQ(sp::make_front_end(cfg, 3).mapping.plane_leaf, cfg.stickypillars.mapping_plane_leaf_skipping);
  // Delta 1's map keeps a finer plane leaf than its scan; at deltas > 1 map and scan share one.
  EXPECT_DOUBLE_EQ(sp::make_front_end(cfg, 1).mapping.map_plane_leaf, cfg.stickypillars.mapping_map_plane_leaf);
  EXPECT_LT(cfg.stickypillars.mapping_map_plane_leaf, cfg.stickypillars.mapping_plane_leaf);
  EXPECT_DOUBLE_EQ(sticky.mapping.map_plane_leaf, 0.0);
  EXPECT_DOUBLE_EQ(loam.mapping.map_plane_leaf, 0.0);  // A-LOAM's own: one leaf
  EXPECT_EQ(sticky.mapping.rounds, 2 + 4 * cfg.stickypillars.mapping_rounds_per_skip);  // delta 5: 4 skipped
  EXPECT_EQ(sp::make_front_end(cfg, 1).mapping.rounds, 2);
  EXPECT_TRUE(sticky.gating.second_guess.enabled);
  EXPECT_DOUBLE_EQ(sticky.gating.second_guess.gap_m, cfg.stickypillars.second_guess_gap_m);
  EXPECT_TRUE(sticky.gating.kinematics.enabled);
  EXPECT_DOUBLE_EQ(sticky.gating.kinematics.max_acceleration, cfg.stickypillars.max_acceleration);
  EXPECT_FALSE(loam.gating.kinematics.enabled);
  cfg.stickypillars.max_acceleration = 0;
  EXPECT_FALSE(sp::make_front_end(cfg, 5).gating.kinematics.enabled);

  cfg.frontend = "icp";
  EXPECT_THROW(sp::make_front_end(cfg, 1), sp::Error);
}

// The scan is split by azimuth for A-LOAM's azimuth rings or a front-end that reads the rings (StickyPillars'
// key-points), and not for the vertical-angle rings with a front-end that does not.
TEST(PipelineFrontEndFactory, TheScanIsSplitByAzimuthOnlyWhenSomethingReadsTheRings) {
  sp::PipelineConfig cfg;
  cfg.frontend = "loam";
  const sp::FrontEndSetup loam = sp::make_front_end(cfg, 1);
  cfg.frontend = "cv";
  const sp::FrontEndSetup cv = sp::make_front_end(cfg, 1);
  cfg.frontend = "stickypillars";
  cfg.stickypillars.weights = std::string(SP_SOURCE_DIR) + "/models/stickypillars.safetensors";
  const sp::FrontEndSetup sticky = sp::make_front_end(cfg, 1);
  sp::FeatureConfig azimuth, vertical;
  vertical.ring_method = "vertical_angle";
  ASSERT_EQ(azimuth.ring_method, "azimuth");
  EXPECT_TRUE(sp::needs_azimuth_split(azimuth, *loam.front_end));
  EXPECT_FALSE(sp::needs_azimuth_split(vertical, *loam.front_end));
  EXPECT_FALSE(sp::needs_azimuth_split(vertical, *cv.front_end));
  EXPECT_TRUE(sp::needs_azimuth_split(vertical, *sticky.front_end));
  EXPECT_TRUE(sp::needs_azimuth_split(azimuth, *sticky.front_end));
}
