// The whole pipeline (features, a front-end, mapping): drift on a short simulated sequence with the A-LOAM,
// constant-velocity and StickyPillars front-ends (the latter at frame deltas 1 and 3 with the shipped
// weights), the StickyPillars fallback on a featureless scan, and bad input (empty and tiny scans must not
// crash: pose kept, warning counted).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "apps/odom_config.hpp"
#include "common/config.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "data/kitti_io.hpp"
#include "odometry/stickypillars_front_end.hpp"
#include "odometry/front_end_factory.hpp"
#include "pipeline/odometry_pipeline.hpp"
#include "simulator/simulator.hpp"
#include "test_helpers.hpp"

namespace {

double rotation_deg(const sp::Pose& T) { return sp::rotation_angle(T.rotation()) * 180.0 / M_PI; }

struct Drift {
  double distance = 0, final_error = 0, final_rotation_deg = 0;
  std::size_t fallbacks = 0;
};

// Runs `frames` simulated frames through a pipeline; errors against the route relative to frame 0.
sp::PipelineConfig loam_config() {
  sp::PipelineConfig cfg;
  cfg.frontend = "loam";
  return cfg;
}

// The urban test world (seed 11) of `frames` frames.
std::unique_ptr<sp::ScanSimulator> urban_simulator(int frames) {
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
  cfg.frames = frames;
  cfg.seed = 11;
  return sp::ScanSimulator::procedural(cfg);
}

// A flat ground disc of 40 rings: no structure for the matcher.
sp::PointCloud featureless_floor() {
  sp::PointCloud flat;
  for (int ring = 0; ring < 40; ++ring)
    for (int k = 0; k < 1500; ++k) {
      const double az = 2 * M_PI * k / 1500, r = 6.0 + 0.5 * ring;
      flat.push_back({float(r * std::cos(az)), float(r * std::sin(az)), -1.73f, 0.3f});
    }
  return flat;
}

Drift run_sequence(const std::string& profile, int frames, const std::string& frontend, int skip = 1) {
  sp::SimulatorConfig sim_cfg = sp::load_simulator_config("", profile);
  sim_cfg.frames = frames;
  sim_cfg.seed = 11;
  auto sim = sp::ScanSimulator::procedural(sim_cfg);
  sp::PipelineConfig cfg;
  cfg.frontend = frontend;
  sp::OdometryPipeline pipeline(cfg);
  const auto& T = sim->route().T_w_lidar;
  Drift d;
  sp::Pose estimate = sp::Pose::Identity();
  int last = 0;
  for (int i = 0; i < frames; i += skip) {
    estimate = pipeline.process(sim->render(std::size_t(i))).T_w_curr;
    if (i > 0) d.distance += (T[std::size_t(i)].translation() - T[std::size_t(last)].translation()).norm();
    last = i;
  }
  frames = (frames + skip - 1) / skip;
  d.fallbacks = pipeline.fallbacks();
  const sp::Pose truth = T[0].inverse() * T[std::size_t(last)];
  const sp::Pose E = estimate.inverse() * truth;
  d.final_error = E.translation().norm();
  d.final_rotation_deg = rotation_deg(E);
  EXPECT_EQ(pipeline.frames(), std::size_t(frames));
  EXPECT_EQ(pipeline.warnings(), 0u);
  EXPECT_EQ(pipeline.timings().total.count(), std::size_t(frames));
  return d;
}

sp::PointCloud ring_of_points(std::size_t n) {
  sp::PointCloud c;
  for (std::size_t i = 0; i < n; ++i) c.push_back({10.f, float(i) * 0.01f, 0.f, 1.f});
  return c;
}

}  // namespace

TEST(LoamPipeline, DriftOnASimulatedUrbanSequence) {
  const Drift d = run_sequence("urban", 80, "loam");
  RecordProperty("distance_m", std::to_string(d.distance));
  RecordProperty("final_error_m", std::to_string(d.final_error));
  ASSERT_GT(d.distance, 30.0);
  // A-LOAM's own level on real KITTI is ~1 % t_rel; on this sequence it reaches ~0.2 % of the distance.
  EXPECT_LT(d.final_error, 0.01 * d.distance) << d.final_error << " m over " << d.distance << " m";
  EXPECT_LT(d.final_rotation_deg, 0.5);
}

TEST(LoamPipeline, ConstantVelocityFrontEndRuns) {
  const Drift d = run_sequence("residential", 40, "cv");
  EXPECT_LT(d.final_error, 0.02 * d.distance) << d.final_error << " m over " << d.distance << " m";
}

// StickyPillars odometry with the shipped weights (models/stickypillars.safetensors).
TEST(StickyPillarsPipeline, DriftAtFrameDeltaOneAndThree) {
  ASSERT_FALSE(sp::default_weights_path().empty()) << "the shipped weights are missing";
  for (int skip : {1, 3}) {
    const Drift d = run_sequence("urban", 90, "stickypillars", skip);
    RecordProperty("final_error_m_delta_" + std::to_string(skip), std::to_string(d.final_error));
    RecordProperty("fallbacks_delta_" + std::to_string(skip), std::to_string(d.fallbacks));
    ASSERT_GT(d.distance, 30.0);
    EXPECT_LT(d.final_error, 0.01 * d.distance) << "delta " << skip << ": " << d.final_error << " m over " << d.distance << " m";
    EXPECT_LT(d.final_rotation_deg, 0.5) << "delta " << skip;
    // The matcher itself tracks: 1 / 3 of the 90 / 30 steps fall back at delta 1 / 3 (1 / 2 with the
    // structure key-points on the plane instead of the quadratic ground), final errors 0.037 / 0.016 m.
    EXPECT_LE(d.fallbacks, 3u) << "delta " << skip;
  }
}

// A featureless scan (a flat ground disc) between real ones: the matcher refuses, the front-end falls back,
// counts it, and the run continues on the matcher afterwards.
TEST(StickyPillarsPipeline, FallbackOnAFeaturelessScan) {
  sp::set_log_level(sp::LogLevel::error);
  auto sim = urban_simulator(30);
  const sp::PointCloud flat = featureless_floor();
  sp::PipelineConfig cfg;
  cfg.frontend = "stickypillars";
  sp::OdometryPipeline pipeline(cfg);
  std::vector<bool> fell_back;
  for (int i = 0; i < 24; ++i) {
    const sp::FrameResult r = pipeline.process(i == 12 ? flat : sim->render(std::size_t(i)));
    fell_back.push_back(r.fallback);
    EXPECT_TRUE(sp::is_rigid(r.T_w_curr.linear()));
  }
  EXPECT_TRUE(fell_back[12] || fell_back[13]);  // matching into or out of the flat scan is refused
  EXPECT_GE(pipeline.fallbacks(), 1u);
  EXPECT_LE(pipeline.fallbacks(), 4u);
  EXPECT_FALSE(fell_back[20]);  // back on the matcher
  sp::set_log_level(sp::LogLevel::info);
}

// A simulated highway (guard rails with a post every 2 m, vehicles alongside) driven along the real KITTI 01
// (../shared; the development world 24 of docs/pipeline_robustness.md, frames 130-160, where the matcher
// refuses most pairs as ambiguous along the road): such a pair, refitted from the prediction (the true motion
// 0.25 m and 0.5 deg off, a constant-velocity error), lands within centimetres of the truth and within the
// gate's delta-1 bound of the prediction, so the gate places it. A prediction a post period off (2 m) is not
// pulled onto the truth.
TEST(StickyPillarsPipeline, AnAmbiguousHighwayPairIsPlacedFromThePrediction) {
  const std::string kitti = sp::test::shared_kitti_root();
  if (kitti.empty()) GTEST_SKIP() << "../shared/kitti absent";
  sp::set_log_level(sp::LogLevel::error);
  sp::SimulatorConfig sim_cfg = sp::load_simulator_config("", "highway");
  sim_cfg.seed = 2718;
  std::vector<sp::Pose> cam = sp::read_poses(kitti + "/poses/01.txt");
  cam.resize(400);
  auto sim = sp::ScanSimulator::along(sim_cfg, sp::route_along_camera_poses(cam, sp::simulator_calibration().Tr, sim_cfg));
  const auto& T = sim->route().T_w_lidar;
  sp::StickyPillarsFrontEnd front_end(sp::StickyPillarsFrontEndConfig{}, sp::LaserOdometryConfig{});
  const sp::PoseGap bound = sp::MotionGate({}, {}, 1).deviation_bound();
  const sp::Features none;
  int ambiguous = 0, placed = 0, placed_from_far = 0;
  double worst = 0, sum = 0;
  for (std::size_t i = 130; i <= 160; ++i) {
    const sp::PointCloud scan = sim->render(i);
    const sp::Pose truth = T[i - 1].inverse() * T[i];
    sp::Pose rough = truth, wrong = truth;
    rough.translation().x() += 0.25;
    rough.linear() = rough.linear() * Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitZ()).matrix();
    wrong.translation().x() -= 2.0;
    if (front_end.estimate(sp::Scan{scan, none}).status != sp::FrontEndStatus::ambiguous || i == 130) continue;
    ++ambiguous;
    const auto placed_near = [&](const sp::Pose& prediction, sp::Pose& T_placed) {
      const sp::FrontEndResult near = front_end.refit_near(prediction);
      T_placed = near.T_last_curr();
      return sp::measured(near.status) && !sp::pose_gap(prediction, T_placed).exceeds(bound.metres, bound.degrees);
    };
    sp::Pose from_rough, from_wrong;
    if (placed_near(rough, from_rough)) {
      const double e = sp::pose_gap(from_rough, truth).metres;
      ++placed, worst = std::max(worst, e), sum += e;
    }
    if (placed_near(wrong, from_wrong) && sp::pose_gap(from_wrong, truth).metres < 1.0) ++placed_from_far;
  }
  const double mean = placed > 0 ? sum / placed : 0;
  std::printf("highway 24, frames 131-160: %d ambiguous, %d placed from the prediction 0.25 m off (mean %.3f m, worst %.3f m)\n",
              ambiguous, placed, mean, worst);
  ASSERT_GE(ambiguous, 5) << "the highway gave too few ambiguous pairs to test";
  EXPECT_GE(placed, ambiguous * 3 / 4);
  EXPECT_LT(mean, 0.06);
  EXPECT_LT(worst, 0.15);
  EXPECT_EQ(placed_from_far, 0);
  sp::set_log_level(sp::LogLevel::info);
}

// A front-end that reports the simulator's true motion, except where its script says otherwise: 'z' zero
// motion (the matcher on a highway whose guard rails run with the car), 'r' a refusal (no pose), 'a' a
// refusal as ambiguous along the road.
class ScriptedFrontEnd : public sp::FrontEnd {
 public:
  ScriptedFrontEnd(const sp::ScanSimulator& sim, std::string script) : sim_(sim), script_(std::move(script)) {}
  std::string name() const override { return "scripted"; }
  sp::FrontEndResult estimate(const sp::Scan&) override {
    const std::size_t i = frame_++;
    const auto& T = sim_.route().T_w_lidar;
    sp::FrontEndResult r = sp::FrontEndResult::from_motion(i == 0 ? sp::Pose::Identity() : T[i - 1].inverse() * T[i]);
    if (i == 0) return r;  // initialising
    r.status = sp::FrontEndStatus::tracked;
    const char c = i < script_.size() ? script_[i] : '.';
    if (c == 'z') r = sp::FrontEndResult::from_motion(sp::Pose::Identity()), r.status = sp::FrontEndStatus::tracked;
    if (c == 'r' || c == 'a') {
      r = sp::FrontEndResult{};
      r.status = c == 'a' ? sp::FrontEndStatus::ambiguous : sp::FrontEndStatus::refused;
      r.reason = "scripted refusal";
    }
    return r;
  }
  void reset() override {}

 private:
  const sp::ScanSimulator& sim_;
  std::string script_;
  std::size_t frame_ = 0;
};

// The kinematic bound (pipeline/motion_gate.hpp): a front-end that reports zero motion
// while the car drives ~0.5 m a frame is refused for the prediction, frame after frame, and the poses stay on
// the ground truth; after a refusal (no pose) the gate waits for the front-end's next pose, after a refusal
// as ambiguous it does not.
TEST(StickyPillarsPipeline, TheKinematicGateRefusesAStalledFrontEnd) {
  sp::set_log_level(sp::LogLevel::error);
  auto sim = urban_simulator(24);
  const std::string script = "........rz.az.zzzzz.....";
  // frame 8 refused, 9 zero (uncertain: the gate waits), 11 ambiguous (held), 12 zero (held), 14-18 zero (held)
  const sp::PipelineConfig cfg;
  sp::OdometryPipeline pipeline(cfg, std::make_unique<ScriptedFrontEnd>(*sim, script));
  const auto& T = sim->route().T_w_lidar;
  std::vector<bool> fell_back;
  double worst = 0;
  for (std::size_t i = 0; i < script.size(); ++i) {
    const sp::FrameResult r = pipeline.process(sim->render(i));
    fell_back.push_back(r.fallback);
    const sp::Pose truth = T[0].inverse() * T[i];
    if (i >= 13) worst = std::max(worst, (r.T_w_curr.translation() - truth.translation()).norm());
  }
  EXPECT_TRUE(fell_back[8]);    // the scripted refusal
  EXPECT_FALSE(fell_back[9]);   // right after it the gate does not hold the front-end to the prediction
  EXPECT_TRUE(fell_back[11]);   // the ambiguous refusal ...
  EXPECT_TRUE(fell_back[12]);   // ... keeps the prediction trusted
  EXPECT_FALSE(fell_back[13]);
  for (std::size_t i = 14; i <= 18; ++i) EXPECT_TRUE(fell_back[i]) << "frame " << i;
  EXPECT_FALSE(fell_back[20]);
  EXPECT_EQ(pipeline.fallbacks(), 8u);
  EXPECT_LT(worst, 0.3) << "the poses follow the prediction and the map through the stall";
  sp::set_log_level(sp::LogLevel::info);
}

// Frame pipelining (process with the next scan) overlaps a scan's own work with the previous scan's
// mapping: the poses and counts must be exactly those of one scan at a time, through a degenerate scan (the
// front-end's reset) and a featureless one (StickyPillars' fallback).
TEST(FramePipelining, SamePosesAsOneScanAtATime) {
  sp::set_log_level(sp::LogLevel::error);
  auto sim = urban_simulator(20);
  std::vector<sp::PointCloud> scans;
  for (std::size_t i = 0; i < 20; ++i) scans.push_back(i == 8 ? sp::PointCloud{} : sim->render(i));
  scans[12] = featureless_floor();  // which the matcher refuses
  for (const std::string frontend : {"loam", "stickypillars"}) {
    sp::PipelineConfig cfg;
    cfg.frontend = frontend;
    sp::OdometryPipeline one(cfg), overlapped(cfg);
    for (std::size_t i = 0; i < scans.size(); ++i) {
      const sp::FrameResult a = one.process(scans[i]);
      const sp::FrameResult b = overlapped.process(scans[i], i + 1 < scans.size() ? &scans[i + 1] : nullptr);
      EXPECT_TRUE(a.T_w_curr.matrix() == b.T_w_curr.matrix()) << frontend << " frame " << i;
      EXPECT_EQ(a.degenerate, b.degenerate);
      EXPECT_EQ(a.fallback, b.fallback);
    }
    EXPECT_EQ(one.warnings(), overlapped.warnings()) << frontend;
    EXPECT_EQ(one.fallbacks(), overlapped.fallbacks()) << frontend;
    EXPECT_GE(one.warnings(), 1u);  // the empty scan
    if (frontend == "stickypillars") {
      EXPECT_GE(one.fallbacks(), 1u);  // the floor
    }
  }
  sp::set_log_level(sp::LogLevel::info);
}

// A caller that announces one scan and then gives another gets an error, not poses from the wrong match.
TEST(FramePipelining, AnotherScanThanTheAnnouncedOneIsAnError) {
  sp::SimulatorConfig sim_cfg = sp::load_simulator_config("", "urban");
  sim_cfg.frames = 3;
  auto sim = sp::ScanSimulator::procedural(sim_cfg);
  const sp::PointCloud a = sim->render(0), b = sim->render(1), c = sim->render(2);
  sp::OdometryPipeline pipeline(loam_config());
  pipeline.process(a, &b);
  try {
    pipeline.process(c);
    FAIL() << "no error";
  } catch (const sp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not the `next` scan"), std::string::npos) << e.what();
  }
}

TEST(LoamPipeline, EmptyAndTinyScansKeepThePredictedPose) {
  sp::set_log_level(sp::LogLevel::error);  // the warnings are expected here
  sp::SimulatorConfig sim_cfg = sp::load_simulator_config("", "urban");
  sim_cfg.frames = 150;
  sim_cfg.seed = 2;
  auto sim = sp::ScanSimulator::procedural(sim_cfg);
  const auto& T = sim->route().T_w_lidar;
  // A stretch of steady driving (constant velocity is the right prediction there): frames f0 .. f0 + 15.
  const std::size_t f0 = sp::test::first_steady_window(T, 15, 0.5, 0.02, 10), f19 = f0 + 9;
  sp::OdometryPipeline pipeline(loam_config());
  sp::FrameResult good;
  for (std::size_t i = f0; i <= f19; ++i) good = pipeline.process(sim->render(i));
  EXPECT_EQ(pipeline.warnings(), 0u);
  // Errors of the poses of the frames after f19 relative to frame f19's estimate.
  auto error_from_19 = [&](const sp::FrameResult& r, std::size_t i) {
    const sp::Pose estimate = good.T_w_curr.inverse() * r.T_w_curr, truth = T[f19].inverse() * T[i];
    return (estimate.translation() - truth.translation()).norm();
  };

  // Frame 20 arrives empty, frame 21 with a handful of points: predicted at constant velocity.
  const sp::FrameResult empty = pipeline.process({});
  EXPECT_TRUE(empty.degenerate);
  EXPECT_FALSE(empty.mapped);
  EXPECT_EQ(pipeline.warnings(), 1u);
  EXPECT_LT(error_from_19(empty, f19 + 1), 0.03);
  const sp::FrameResult tiny = pipeline.process(ring_of_points(20));
  EXPECT_TRUE(tiny.degenerate);
  EXPECT_EQ(pipeline.warnings(), 2u);
  EXPECT_LT(error_from_19(tiny, f19 + 2), 0.06);

  // Good scans afterwards are tracked again (the front-end restarts, mapping refines).
  for (std::size_t i = f19 + 3; i < f19 + 6; ++i) {
    const sp::FrameResult back = pipeline.process(sim->render(i));
    EXPECT_FALSE(back.degenerate);
    EXPECT_TRUE(back.mapped);
    EXPECT_LT(error_from_19(back, i), 0.05) << "frame " << i;
  }
  EXPECT_EQ(pipeline.warnings(), 2u);
  EXPECT_EQ(pipeline.frames(), 15u);
  sp::set_log_level(sp::LogLevel::info);
}

TEST(LoamPipeline, EmptyFirstScans) {
  sp::set_log_level(sp::LogLevel::error);
  sp::OdometryPipeline pipeline(loam_config());
  for (int i = 0; i < 3; ++i) {
    const sp::FrameResult r = pipeline.process(i == 1 ? ring_of_points(3) : sp::PointCloud{});
    EXPECT_TRUE(r.degenerate);
    EXPECT_TRUE(r.T_w_curr.isApprox(sp::Pose::Identity()));
  }
  EXPECT_EQ(pipeline.warnings(), 3u);
  sp::set_log_level(sp::LogLevel::info);
}

TEST(LoamPipeline, UnusableConfigIsRejected) {
  sp::PipelineConfig cfg;
  cfg.frontend = "stickypillars";
  cfg.stickypillars.weights = "/no/such/weights.safetensors";
  EXPECT_ANY_THROW(sp::OdometryPipeline{cfg});
  cfg.frontend = "orb";
  EXPECT_ANY_THROW(sp::OdometryPipeline{cfg});
  sp::PipelineConfig bad_rings = loam_config();
  bad_rings.features.ring_method = "by_colour";
  EXPECT_ANY_THROW(sp::OdometryPipeline{bad_rings});
}

// The shipped configs document every default: configs/aloam.yaml (all of A-LOAM's keys, front-end loam)
// and configs/stickypillars.yaml (the StickyPillars keys) load into exactly the built-in defaults, so a
// value changed in code but not in the YAML (or the reverse) fails here. Loaded as sp_odom loads them.
TEST(PipelineConfigFiles, ShippedConfigsAreTheDefaults) {
  sp::OdomConfig loam_defaults;
  loam_defaults.pipeline.frontend = "loam";
  const auto aloam = sp::load_config<sp::OdomConfig>(std::string(SP_SOURCE_DIR) + "/configs/aloam.yaml");
  EXPECT_EQ(sp::config_to_yaml(aloam), sp::config_to_yaml(loam_defaults));
  const auto sticky = sp::load_config<sp::OdomConfig>(std::string(SP_SOURCE_DIR) + "/configs/stickypillars.yaml");
  EXPECT_EQ(sp::config_to_yaml(sticky), sp::config_to_yaml(sp::OdomConfig{}));
}
