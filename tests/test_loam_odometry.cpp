// A-LOAM frame-to-frame odometry: recovery of a known motion between two simulated scans (and between two
// real KITTI scans when ../shared/kitti is present), the constant-velocity front-end and the factory.
#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <filesystem>
#include <random>
#include <vector>

#include "common/error.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "data/sequence.hpp"
#include "odometry/constant_velocity.hpp"
#include "odometry/laser_odometry.hpp"
#include "odometry/ring_index.hpp"
#include "odometry/stickypillars_front_end.hpp"
#include "odometry/front_end_factory.hpp"
#include "pipeline/motion_gate.hpp"
#include "simulator/simulator.hpp"

namespace {

double rotation_deg(const sp::Pose& T) { return sp::rotation_angle(T.rotation()) * 180.0 / M_PI; }

// Error of an estimated relative pose against the truth: translation (m) and rotation (deg).
std::pair<double, double> pose_error(const sp::Pose& estimate, const sp::Pose& truth) {
  const sp::Pose E = estimate.inverse() * truth;
  return {E.translation().norm(), rotation_deg(E)};
}

// Feeds `scans` in order; returns the estimated motion of each scan after the first (the last one's
// status and correspondence counts are checked).
std::vector<sp::Pose> estimate_motions(sp::FrontEnd& fe, const std::vector<sp::PointCloud>& scans) {
  const sp::FeatureConfig features;
  std::vector<sp::Pose> motions;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const sp::Features f = sp::extract_features(scans[i], features);
    const sp::FrontEndResult r = fe.estimate(sp::Scan{scans[i], f});
    EXPECT_EQ(r.status, i == 0 ? sp::FrontEndStatus::initialising : sp::FrontEndStatus::tracked);
    if (i == 0) continue;
    EXPECT_GT(r.edge_correspondences, 50);
    EXPECT_GT(r.plane_correspondences, 200);
    motions.push_back(r.T_last_curr());
  }
  return motions;
}

}  // namespace

// A-LOAM solves 2 rounds x 4 Ceres iterations with a Huber loss: from a standing start it recovers only part
// of a 0.9 m motion (about 0.25 m a round), and the constant-velocity start carries the estimate to the
// truth within three frames. That is the regime it runs in, and the one tested here.
TEST(LoamOdometry, RecoversSimulatedMotion) {
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
  cfg.frames = 150;
  cfg.seed = 3;
  // Ideal sensor geometry: this tests the estimator; KITTI's elevation artefact is covered by the real scans.
  cfg.sensor.elevation_bias_deg = 0;
  auto sim = sp::ScanSimulator::procedural(cfg);
  // Drives start slowly (as KITTI's do): test where the car moves steadily at more than 0.6 m a frame.
  const std::size_t first = sp::test::first_steady_window(sim->route().T_w_lidar, 7, 0.6, 0.05, 10), last = first + 6;
  std::vector<sp::PointCloud> scans;
  for (std::size_t i = first; i <= last; ++i) scans.push_back(sim->render(i));

  sp::LaserOdometry odometry(sp::LaserOdometryConfig{});
  const std::vector<sp::Pose> motions = estimate_motions(odometry, scans);
  for (std::size_t k = 3; k < motions.size(); ++k) {  // after three frames of warm-up
    const std::size_t i = first + k + 1;
    const sp::Pose truth = sim->route().T_w_lidar[i - 1].inverse() * sim->route().T_w_lidar[i];
    ASSERT_GT(truth.translation().norm(), 0.5);  // the car is moving
    const auto [t_err, r_err] = pose_error(motions[k], truth);
    EXPECT_LT(t_err, 0.02) << "frame " << i << ", motion " << truth.translation().transpose();
    EXPECT_LT(r_err, 0.05) << "frame " << i;
  }

  // With enough association rounds the estimator converges from identity in a single frame pair.
  sp::LaserOdometryConfig many;
  many.association_rounds = 8;
  sp::LaserOdometry converged(many);
  const sp::Pose truth = sim->route().T_w_lidar[last - 1].inverse() * sim->route().T_w_lidar[last];
  const auto [t_err, r_err] = pose_error(estimate_motions(converged, {scans[scans.size() - 2], scans.back()})[0], truth);
  EXPECT_LT(t_err, 0.02);
  EXPECT_LT(r_err, 0.05);
}

TEST(LoamOdometry, RecoversRealKittiMotion) {
  const std::filesystem::path root = std::filesystem::path(SP_SHARED_DIR) / "kitti";
  if (!std::filesystem::exists(root / "sequences/00/velodyne/000002.bin") ||
      !std::filesystem::exists(root / "semantic_kitti_poses/00.txt"))
    GTEST_SKIP() << "no real KITTI fixtures under " << root;
  const sp::KittiSequence seq(root.string(), "00");
  // SemanticKITTI's poses are frame-to-frame accurate (~2 cm) at the start of 00; the official ones are not.
  const std::vector<sp::Pose> P = sp::read_poses((root / "semantic_kitti_poses/00.txt").string());
  auto truth = [&](std::size_t i) {
    return sp::relative_pose(sp::lidar_pose_from_camera(P[i - 1], seq.Tr()), sp::lidar_pose_from_camera(P[i], seq.Tr()));
  };
  sp::LaserOdometry odometry(sp::LaserOdometryConfig{});
  const std::vector<sp::Pose> motions = estimate_motions(odometry, {seq.cloud(0), seq.cloud(1), seq.cloud(2)});
  // 0 -> 1 starts from a standing start (0.67 m to recover), 1 -> 2 from the 0 -> 1 estimate.
  const auto [t01, r01] = pose_error(motions[0], truth(1));
  EXPECT_LT(t01, 0.10);
  EXPECT_LT(r01, 0.15);
  const auto [t12, r12] = pose_error(motions[1], truth(2));
  EXPECT_LT(t12, 0.03) << "motion " << truth(2).translation().transpose();
  EXPECT_LT(r12, 0.1);
}

// Constant velocity measures nothing: the gate takes its prediction, the last refined motion.
TEST(LoamOdometry, ConstantVelocityTakesThePredictionOfTheRefinedMotion) {
  sp::ConstantVelocityFrontEnd cv;
  sp::MotionGate gate({}, {}, 1);
  const sp::PointCloud no_points;
  const sp::Features none;
  const sp::FrontEndResult first = cv.estimate(sp::Scan{no_points, none});
  EXPECT_EQ(first.status, sp::FrontEndStatus::initialising);
  sp::MotionGate::Decision d = gate.decide(cv, first);
  EXPECT_EQ(d.record.decision, sp::GateDecision::initialising);
  sp::MappingResult mapped;
  gate.observe(d, sp::Pose::Identity(), mapped);
  sp::Pose motion = sp::Pose::Identity();
  motion.translation() = Eigen::Vector3d(1.0, 0.1, 0);
  motion.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  sp::Pose T_w_last = sp::Pose::Identity();
  T_w_last.translation() = Eigen::Vector3d(5, -2, 0.5);
  T_w_last.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  mapped.T_w_curr = T_w_last * motion;  // the map refined this motion
  d = gate.decide(cv, cv.estimate(sp::Scan{no_points, none}));
  gate.observe(d, T_w_last, mapped);
  const sp::FrontEndResult r = cv.estimate(sp::Scan{no_points, none});
  EXPECT_EQ(r.status, sp::FrontEndStatus::predicted);
  d = gate.decide(cv, r);
  EXPECT_EQ(d.record.decision, sp::GateDecision::predicted);
  EXPECT_FALSE(d.record.fallback());
  EXPECT_LT(pose_error(d.T_last_curr, motion).first, 1e-12);
  EXPECT_LT(pose_error(d.T_last_curr, motion).second, 1e-6);
}

TEST(LoamOdometry, FrontEndFactory) {
  const sp::LaserOdometryConfig cfg;
  EXPECT_EQ(sp::make_front_end("loam", cfg)->name(), "loam");
  EXPECT_EQ(sp::make_front_end("cv", cfg)->name(), "cv");
  // StickyPillars with weights that do not exist: an error naming the file.
  sp::StickyPillarsFrontEndConfig sp_cfg;
  sp_cfg.weights = "/no/such/weights.safetensors";
  try {
    sp::make_front_end("stickypillars", cfg, sp_cfg);
    FAIL() << "missing weights must be an error";
  } catch (const sp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/weights.safetensors"), std::string::npos) << e.what();
  }
  sp_cfg.weights = "";
  sp_cfg.fallback = "icp";
  EXPECT_THROW(sp::make_front_end("stickypillars", cfg, sp_cfg), sp::Error);
  EXPECT_THROW(sp::make_front_end("icp", cfg), sp::Error);
}

TEST(LoamOdometry, FewCorrespondencesAreReported) {
  sp::LaserOdometry odometry(sp::LaserOdometryConfig{});
  sp::Features f;
  f.flat = f.less_flat = {{10, 0, 0, 0}, {10, 1, 0, 0}};
  odometry.estimate(f);
  const sp::FrontEndResult r = odometry.estimate(f);
  EXPECT_EQ(r.status, sp::FrontEndStatus::few_correspondences);
  EXPECT_LT(r.T_last_curr().translation().norm(), 1e-9);  // nothing to move the estimate
}

TEST(LoamRingIndex, MatchesBruteForce) {
  // Five rings of random points (ranges 5-60 m, any azimuth, some heights), stored ring by ring.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> range(5, 60), azimuth(-M_PI, M_PI), height(-2, 3);
  sp::PointCloud cloud;
  for (int r = 0; r < 5; ++r)
    for (int k = 0; k < 400; ++k) {
      const double rho = range(rng), a = azimuth(rng);
      cloud.push_back({float(rho * std::cos(a)), float(rho * std::sin(a)), float(height(rng)), float(r)});
    }
  sp::RingIndex index;
  index.build(cloud);
  ASSERT_EQ(index.size(), cloud.size());
  int found = 0;
  for (int q = 0; q < 300; ++q) {
    const double rho = range(rng), a = azimuth(rng);
    const Eigen::Vector3d x(rho * std::cos(a), rho * std::sin(a), height(rng));
    const int ring = q % 6;  // ring 5 is empty
    const std::size_t exclude = std::size_t(q) % cloud.size();
    const double max_d2 = q % 2 ? 25.0 : 4.0;
    std::size_t best = cloud.size();
    double best_d2 = max_d2;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (int(cloud[i].intensity) != ring || i == exclude) continue;
      const double d2 = (cloud[i].xyzd() - x).squaredNorm();
      if (d2 < best_d2) best_d2 = d2, best = i;
    }
    const sp::RingIndex::Hit hit = index.nearest(ring, x, max_d2, exclude);
    ASSERT_EQ(hit.found, best < cloud.size()) << q;
    if (hit.found) {
      EXPECT_EQ(hit.index, best) << q;
      ++found;
    }
  }
  EXPECT_GT(found, 100);  // the queries do find points
}
