// StickyPillarsMatcher end to end with a random-weight model (a refusal is fine with random weights: the
// status logic is asserted, not accuracy), the shipped config, and the sp_match command-line contract.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "common/error.hpp"
#include "common/pose.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "matcher/stickypillars.hpp"
#include "simulator/simulator.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

ModelDims test_dims() {
  ModelDims d;
  d.points_per_pillar = 32;  // smaller than the paper's 128: a fast test
  d.position_scale = 20.0;
  return d;
}

struct Pair {
  PointCloud a, b;
  Pose T_a_b;
};

Pair simulated_pair() {
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.frames = 3;
  auto sim = ScanSimulator::procedural(cfg);
  return {sim->render(1), sim->render(2), relative_pose(sim->route().T_w_lidar[1], sim->route().T_w_lidar[2])};
}

TEST(MatcherEndToEnd, RandomWeightsGiveAStatus) {
  const Pair p = simulated_pair();
  MatcherConfig cfg;
  StickyPillarsMatcher m(cfg, StickyPillarsNet(random_model(test_dims(), 3)));
  const MatchResult r = m.match(p.a, p.b);
  EXPECT_EQ(r.keypoints_a.size(), cfg.keypoints.count);
  EXPECT_EQ(r.keypoints_b.size(), cfg.keypoints.count);
  EXPECT_NE(to_string(r.status), "unknown");
  EXPECT_EQ(r.inlier.size(), r.matches.size());
  for (const Match& x : r.matches) EXPECT_GE(x.confidence, cfg.matching.min_confidence);
  if (r.ok()) {
    EXPECT_GE(r.inliers, cfg.pose.min_inliers);
    EXPECT_TRUE(is_rigid(r.T_a_b.linear(), 1e-6));
  } else {
    EXPECT_TRUE(r.T_a_b.matrix().isIdentity());  // a refusal never carries a pose
  }
  if (int(r.matches.size()) < cfg.pose.min_matches) {
    EXPECT_EQ(r.status, PoseStatus::too_few_matches);
  }
  EXPECT_GT(r.timings.network, 0.0);
  EXPECT_GE(r.timings.total, r.timings.network + r.timings.sinkhorn);

  // Scans too small for key-points: a clear refusal before the network.
  const PointCloud tiny(std::size_t(5), PointXYZI{5.f, 1.f, 0.f, 0.f});
  EXPECT_EQ(m.match(tiny, p.b).status, PoseStatus::too_few_keypoints);
}

// Scans encoded once (encode(), as the odometry keeps its last scan) give the match of the raw features to
// the last bit, in either role; an encoded scan is not encoded again, and a scan too small is left alone.
TEST(MatcherEndToEnd, EncodedScansGiveTheSameMatch) {
  const Pair p = simulated_pair();
  StickyPillarsMatcher m(MatcherConfig{}, StickyPillarsNet(random_model(test_dims(), 4)));
  ScanFeatures a = m.describe(p.a), b = m.describe(p.b);
  const MatchResult raw = m.match(a, b), raw_ba = m.match(b, a);
  ASSERT_FALSE(raw.matches.empty());  // something to compare
  m.encode(a);
  m.encode(b);
  ASSERT_EQ(a.encoded.rows(), test_dims().feature_dim);
  ASSERT_EQ(a.encoded.cols(), a.keypoints.xyz.cols());
  const Eigen::MatrixXf a_state = a.encoded;
  m.encode(a);
  EXPECT_TRUE(a.encoded == a_state);
  for (const auto& [encoded, plain] : {std::pair{m.match(a, b), raw}, std::pair{m.match(b, a), raw_ba}}) {
    EXPECT_EQ(encoded.status, plain.status);
    ASSERT_EQ(encoded.matches.size(), plain.matches.size());
    for (std::size_t k = 0; k < plain.matches.size(); ++k) {
      EXPECT_EQ(encoded.matches[k].a, plain.matches[k].a);
      EXPECT_EQ(encoded.matches[k].b, plain.matches[k].b);
      EXPECT_EQ(encoded.matches[k].confidence, plain.matches[k].confidence);
    }
    EXPECT_TRUE(encoded.T_a_b.matrix() == plain.T_a_b.matrix());
  }
  ScanFeatures tiny = m.describe(PointCloud(std::size_t(5), PointXYZI{5.f, 1.f, 0.f, 0.f}));
  m.encode(tiny);
  EXPECT_EQ(tiny.encoded.size(), 0);
}

// refine_near refits the pair matched last from a guess (the shipped weights: the test asserts accuracy): from
// the true motion 0.2 m and 0.5 deg off it comes back within 5 cm; a guess 20 m off overlays nothing and is
// refused; a pair other than the one matched last is an error, not a pose from another pair's assignment.
TEST(MatcherEndToEnd, RefineNearRefitsThePairMatchedLastFromAGuess) {
  if (default_weights_path().empty()) GTEST_SKIP() << "the shipped weights are missing";
  const Pair p = simulated_pair();
  StickyPillarsMatcher m(MatcherConfig{}, default_weights_path());
  const ScanFeatures a = m.describe(p.a), b = m.describe(p.b);
  ASSERT_TRUE(m.match(a, b).ok());
  Pose rough = p.T_a_b;
  rough.translation().x() += 0.2;
  rough.linear() = rough.linear() * Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitZ()).matrix();
  const MatchResult near = m.refine_near(a, b, rough);
  ASSERT_TRUE(near.ok()) << to_string(near.status);
  EXPECT_LT(pose_gap(near.T_a_b, p.T_a_b).metres, 0.05);
  EXPECT_LT(pose_gap(near.T_a_b, p.T_a_b).degrees, 0.2);
  Pose far = p.T_a_b;
  far.translation().y() += 20;
  EXPECT_FALSE(m.refine_near(a, b, far).ok());
  EXPECT_THROW(m.refine_near(b, a, rough), Error);
}

TEST(MatcherEndToEnd, ShippedConfigIsTheDefaults) {
  const std::string path = std::string(SP_SOURCE_DIR) + "/configs/matcher.yaml";
  const MatcherConfig loaded = load_config<MatcherConfig>(path);
  EXPECT_EQ(config_to_yaml(loaded), config_to_yaml(MatcherConfig{}));
  const auto dir = test::temp_dir("cfg");
  test::write_file(dir / "bad.yaml", "keypoints:\n  cuont: 3\n");
  EXPECT_THROW(load_config<MatcherConfig>((dir / "bad.yaml").string()), Error);
}

int run(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

TEST(MatcherEndToEnd, CommandLineContract) {
  const auto dir = test::temp_dir("cli");
  const Pair p = simulated_pair();
  const std::string a = (dir / "a.bin").string(), b = (dir / "b.bin").string();
  write_velodyne_bin(a, p.a);
  write_velodyne_bin(b, p.b);
  const std::string w = (dir / "w.safetensors").string();
  write_safetensors(w, random_model(test_dims(), 4));
  std::ofstream(dir / "gt.txt") << format_kitti_pose(p.T_a_b) << "\n";
  const std::string bin = SP_MATCH_BIN, json = (dir / "out.json").string(), svg = (dir / "out.svg").string();
  ASSERT_EQ(run(bin + " " + a + " " + b + " --weights " + w + " --json " + json + " --svg " + svg + " --gt-pose " +
                (dir / "gt.txt").string() + " --threads 1"),
            0);
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j["status"].is_string());
  EXPECT_TRUE(j["matches"].is_number_integer());
  EXPECT_TRUE(j["inliers"].is_number_integer());
  ASSERT_EQ(j["T_a_b"].size(), 4u);
  for (const auto& row : j["T_a_b"]) EXPECT_EQ(row.size(), 4u);
  EXPECT_EQ(j["T_a_b"][3][3].get<double>(), 1.0);
  EXPECT_EQ(j["estimator"].get<std::string>(), "ransac_then_consensus");  // the default pose.estimator
  EXPECT_TRUE(j["overlap"].is_number());
  EXPECT_TRUE(j["ground_applied"].is_boolean());
  EXPECT_TRUE(j["ground_cells"].is_number_integer());
  EXPECT_TRUE(std::filesystem::file_size(svg) > 1000);
  EXPECT_EQ(j["elevation_correction_deg"].get<double>(), 0.205);  // KITTI's artefact undone, as sp_odom does
  ASSERT_EQ(run(bin + " " + a + " " + b + " --weights " + w + " --json " + json + " --elevation-correction 0 --threads 1"), 0);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(json))["elevation_correction_deg"].get<double>(), 0.0);
  EXPECT_NE(run(bin + " " + a + " " + b + " --weights " + w + " --elevation-correction 5"), 0);  // beyond +-2 deg
  // Errors: a broken weight file, no weights, a missing scan.
  std::ofstream(dir / "broken.safetensors") << "not a model";
  EXPECT_NE(run(bin + " " + a + " " + b + " --weights " + (dir / "broken.safetensors").string()), 0);
  if (default_weights_path().empty()) {
    EXPECT_NE(run(bin + " " + a + " " + b), 0);
  }
  EXPECT_NE(run(bin + " " + a + " " + (dir / "none.bin").string() + " --weights " + w), 0);
}

}  // namespace
}  // namespace sp
