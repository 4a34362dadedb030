// Registration methods and the benchmark runner on simulated pairs.
#include <gtest/gtest.h>

#include <fstream>

#include "common/error.hpp"
#include "data/frames.hpp"
#include "evaluation/registration_bench.hpp"
#include "matcher/model.hpp"
#include "matcher/safetensors.hpp"
#include "matcher/stickypillars.hpp"
#include "sim_helpers.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

TEST(RegistrationMethods, RecoverTheMotionOfAConsecutivePair) {
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.frames = 40;
  auto sim = ScanSimulator::procedural(cfg);
  const PointCloud a = sim->render(38), b = sim->render(39);
  const Pose T_gt = relative_pose(sim->route().T_w_lidar[38], sim->route().T_w_lidar[39]);
  ASSERT_GT(T_gt.translation().norm(), 0.5);
  RegistrationMethodsConfig mc;
  for (const std::string name : {"icp_p2plane", "gicp", "ndt", "loam"}) {
    auto m = make_registration_method(name, mc);
    const RegistrationOutput out = m->align(a, b);
    ASSERT_TRUE(out.ok) << name;
    const double terr = (out.T_source_target.translation() - T_gt.translation()).norm();
    const double rerr = rotation_error_chordal(out.T_source_target.linear(), T_gt.linear()) * 180.0 / M_PI;
    EXPECT_LT(terr, 0.15) << name << " true motion " << T_gt.translation().norm();
    EXPECT_LT(rerr, 0.3) << name;
  }
  // With A-LOAM's own 2 rounds (built for a constant-velocity prediction) the step from identity moves
  // towards the truth but does not reach it: why A-LOAM breaks when frames are skipped.
  RegistrationMethodsConfig two_rounds = mc;
  two_rounds.loam.association_rounds = 2;
  const RegistrationOutput loam = make_registration_method("loam", two_rounds)->align(a, b);
  ASSERT_TRUE(loam.ok);
  const double loam_err = (loam.T_source_target.translation() - T_gt.translation()).norm();
  EXPECT_LT(loam_err, 0.9 * T_gt.translation().norm());
  EXPECT_GT(loam_err, 0.15);
  EXPECT_THROW(make_registration_method("magic", mc), Error);
  if (default_weights_path().empty()) {  // a tree without models/: a clear error, not a random pose
    EXPECT_THROW(make_registration_method("stickypillars", mc), Error);
  }
}

TEST(RegistrationBench, WritesPairsAsProducedAndResumes) {
  const auto root = test::temp_dir("root");
  test::simulate_short_sequence(root, "09", "country", 35);
  RegistrationBenchConfig cfg;
  cfg.sequences = {9};
  cfg.max_pairs = 3;
  const std::string csv = (root / "pairs.csv").string();
  const auto rows = run_registration_bench(root.string(), {"loam"}, cfg, csv, 1, false);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].summary.pairs, 3);
  auto lines = [&] {
    std::ifstream in(csv);
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    return n;
  };
  EXPECT_EQ(lines(), 4);  // header + 3 pairs
  // A rerun finds every pair in the CSV and registers nothing again.
  const auto again = run_registration_bench(root.string(), {"loam"}, cfg, csv, 1, false);
  EXPECT_EQ(lines(), 4);
  EXPECT_NEAR(again[0].summary.trans_mean, rows[0].summary.trans_mean, 1e-5);  // CSV keeps 6 decimals
  const std::string md = registration_table_markdown(rows);
  EXPECT_NE(md.find("A-LOAM frame-to-frame"), std::string::npos);
  EXPECT_NE(md.find("paper (real KITTI): StickyPillars | 0.109 / 1.439"), std::string::npos);
  EXPECT_THROW(run_registration_bench(root.string(), {"loam"}, RegistrationBenchConfig{}, csv, 1, false), Error);  // no 08
}

// StickyPillars behind the same interface: with a (random-weight) model file it runs on a pair and either
// returns a rigid pose or refuses; it never returns a non-rigid transform.
TEST(RegistrationMethods, StickyPillarsRunsWithAWeightFile) {
  const auto dir = test::temp_dir("sp");
  RegistrationMethodsConfig mc;
  mc.stickypillars_weights = (dir / "random.safetensors").string();
  write_safetensors(mc.stickypillars_weights, random_model(ModelDims{}, 7));
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.frames = 12;
  auto sim = ScanSimulator::procedural(cfg);
  auto m = make_registration_method("stickypillars", mc);
  EXPECT_EQ(m->label(), "StickyPillars");
  const RegistrationOutput out = m->align(sim->render(10), sim->render(11));
  EXPECT_TRUE(is_rigid(out.T_source_target.linear(), 1e-6));
  mc.stickypillars_weights = (dir / "missing.safetensors").string();
  EXPECT_THROW(make_registration_method("stickypillars", mc), Error);
}

}  // namespace
}  // namespace sp
