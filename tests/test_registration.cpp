// Registration methods and the benchmark runner on simulated pairs.
#include <gtest/gtest.h>

#include <fstream>

#include "common/error.hpp"
#include "data/elevation_correction.hpp"
#include "data/frames.hpp"
#include "data/sequence.hpp"
#include <nlohmann/json.hpp>

#include "evaluation/registration/displacement_bench.hpp"
#include "evaluation/registration/pseudo_ground_truth.hpp"
#include "evaluation/registration/registration_bench.hpp"
#include "matcher/ground.hpp"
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

// Why every reader of KITTI scans corrects the elevation artefact (data/elevation_correction.hpp) before it
// registers a pair: the simulator's sensor has KITTI's 0.205 deg, under which the ground of two scans 12 m
// apart bends down about two different centres, and the matcher's ground step, started from the true pose,
// tilts it by about 0.01 deg a metre (docs/matcher.md#sp_match). On the corrected scans it stays level.
TEST(ElevationCorrection, KeepsAPairsGroundStepLevel) {
  SimulatorConfig cfg = load_simulator_config("", "residential");
  cfg.frames = 160;
  ASSERT_NEAR(cfg.sensor.elevation_bias_deg, kKittiElevationCorrectionDeg, 1e-12);
  auto sim = ScanSimulator::procedural(cfg);
  const auto& T_w = sim->route().T_w_lidar;
  std::size_t j = 100;
  while (j + 1 < T_w.size() && (T_w[j].translation() - T_w[100].translation()).norm() < 12.0) ++j;
  const Pose T_true = relative_pose(T_w[100], T_w[j]);
  ASSERT_GT(T_true.translation().norm(), 11.5);
  const GroundAlignConfig gcfg;
  auto tilt_from_truth = [&](double correction_deg) {
    PointCloud a = sim->render(100), b = sim->render(j);
    correct_elevation(a, correction_deg);
    correct_elevation(b, correction_deg);
    const GroundAlignment g = align_ground(ground_heights(a, gcfg), ground_heights(b, gcfg), T_true, gcfg);
    EXPECT_TRUE(g.applied) << correction_deg;
    const Eigen::Vector3d z = g.T_a_b.linear().col(2), z_true = T_true.linear().col(2);
    return std::acos(std::min(1.0, z.dot(z_true))) * 180.0 / M_PI;
  };
  const double raw = tilt_from_truth(0), corrected = tilt_from_truth(kKittiElevationCorrectionDeg);
  std::printf("ground step from the truth, %.1f m apart: tilt %.3f deg as stored, %.3f deg corrected\n",
              T_true.translation().norm(), raw, corrected);
  EXPECT_GT(raw, 0.06);
  EXPECT_LT(corrected, 0.04);
  EXPECT_LT(corrected, 0.5 * raw);
  EXPECT_EQ(RegistrationMethodsConfig{}.elevation_correction_deg, kKittiElevationCorrectionDeg);
  EXPECT_EQ(PseudoGroundTruthConfig{}.elevation_correction_deg, kKittiElevationCorrectionDeg);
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

// Pairs by displacement: a straight route of 1 m a frame puts pair (s, t) into bin floor(|t - s| / 2).
TEST(DisplacementBench, PairsAreBinnedByTrueDisplacementAndSubsampledEvenly) {
  std::vector<Pose> poses;
  for (int i = 0; i < 20; ++i) {
    Pose p = Pose::Identity();
    p.translation() = Eigen::Vector3d(1.0 * i, 0, 0);
    poses.push_back(p);
  }
  DisplacementBenchConfig cfg;
  cfg.bin_width = 2, cfg.max_displacement = 8, cfg.pairs_per_bin = 1000;
  const auto all = select_displacement_pairs(poses, cfg);
  // bin 0: displacement 1 (19 pairs); bin 1: 2, 3 (18 + 17); bin 2: 4, 5; bin 3: 6, 7; 8 m and more: none
  std::vector<int> per_bin(4, 0);
  for (const auto& p : all) {
    ASSERT_LT(p.source, p.target);
    ASSERT_EQ(p.bin, int(p.displacement / 2));
    ASSERT_NEAR(p.displacement, double(p.target - p.source), 1e-9);
    ++per_bin[std::size_t(p.bin)];
  }
  EXPECT_EQ(per_bin, (std::vector<int>{19, 35, 31, 27}));
  cfg.pairs_per_bin = 3;
  const auto sub = select_displacement_pairs(poses, cfg);
  ASSERT_EQ(sub.size(), 12u);
  EXPECT_LT(sub[0].source, sub[1].source);  // spread over the sequence
  EXPECT_LT(sub[1].source, sub[2].source);
  // Counterparts: a set against itself moved by T, under T, is all mutual; under identity none within 0.1 m.
  Eigen::Matrix3Xf a(3, 4);
  a << 0, 5, 0, 3, 0, 0, 5, 3, 0, 0, 0, 1;
  Pose T = Pose::Identity();
  T.translation().x() = 0.2;
  const Eigen::Matrix3Xf b = a.colwise() - Eigen::Vector3f(0.2f, 0, 0);  // b = T^-1 a
  const Counterparts c = count_counterparts(a, b, T, cfg);
  EXPECT_EQ(c.mutual, 4);
  EXPECT_EQ(c.near, 4);
  const Counterparts none = count_counterparts(a, b, Pose::Identity(), cfg);
  EXPECT_EQ(none.mutual, 0);
  EXPECT_EQ(none.near, 4);  // 0.2 m apart: within 0.3
}

// The runner on a simulated sequence: GICP registers the near pairs; the counterparts of both selectors are
// counted; the markdown and the JSON carry the same numbers.
TEST(DisplacementBench, RunsMethodsAndSelectorsOnASimulatedSequence) {
  const auto root = test::temp_dir("root");
  test::simulate_short_sequence(root, "20", "urban", 30);
  KittiSequence seq(root.string(), "20");
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < seq.size(); ++i) poses.push_back(seq.gt_lidar(i));
  DisplacementBenchConfig cfg;
  cfg.bin_width = 1.5, cfg.max_displacement = 4.5, cfg.pairs_per_bin = 2;
  const std::string csv = (root / "pairs.csv").string();
  const DisplacementReport rep = run_displacement_bench(root.string(), "20", poses, {"gicp"}, {"smoothness", "structure"},
                                                        RegistrationMethodsConfig{}, cfg, csv, 1, false);
  ASSERT_EQ(rep.bins, (std::vector<std::string>{"0-1.5", "1.5-3", "3-4.5"}));
  ASSERT_EQ(rep.method_bins.size(), 1u);
  const BinStats& near = rep.method_bins[0][0];
  EXPECT_EQ(near.pairs, 2);
  EXPECT_EQ(near.success, 2);
  EXPECT_LT(near.trans_mean_m, 0.2);
  ASSERT_EQ(rep.selector_bins.size(), 2u);
  for (const auto& s : rep.selector_bins) {
    EXPECT_EQ(s[0].keypoints_mean, 500);
    EXPECT_GT(s[0].mutual_mean, 20);  // real counterparts, not zero
    EXPECT_LE(s[0].mutual_mean, s[0].near_mean);
  }
  const auto j = nlohmann::json::parse(displacement_report_json(rep));
  EXPECT_EQ(j["methods"]["gicp"][0]["success"], 2);
  EXPECT_NEAR(j["keypoints"]["structure"][2]["mutual_mean"].get<double>(), rep.selector_bins[1][2].mutual_mean, 1e-9);
  // The paper's key-points lose their counterparts with displacement (measured 139 at 0-3 m, 60 at 3-6 m).
  EXPECT_LT(rep.selector_bins[0][2].mutual_mean, rep.selector_bins[0][0].mutual_mean);
  const std::string md = displacement_report_markdown(rep);
  EXPECT_NE(md.find("| gicp | 2/2, 0 ref."), std::string::npos) << md;
  std::ifstream in(csv);
  int lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 1 + 6 * 3);  // header; 6 pairs x (2 selectors + 1 method)
  // A reference off by 0.15 m (in a direction turning from frame to frame) loses counterparts; refined pair
  // by pair by GICP it gets them back.
  std::vector<Pose> off = poses;
  for (std::size_t i = 0; i < off.size(); ++i)
    off[i].translation() += 0.15 * Eigen::Vector3d(std::cos(1.7 * double(i)), std::sin(1.7 * double(i)), 0);
  const auto worse = run_displacement_bench(root.string(), "20", off, {}, {"structure"}, {}, cfg, "", 1, false);
  DisplacementBenchConfig refine = cfg;
  refine.refine_reference = true;
  const auto fixed = run_displacement_bench(root.string(), "20", off, {}, {"structure"}, {}, refine, "", 1, false);
  EXPECT_EQ(fixed.refined, 6);
  EXPECT_GT(fixed.refine_change_mean, 0.05);
  double clean = 0, bad = 0, repaired = 0;
  for (std::size_t b = 0; b < 3; ++b)
    clean += rep.selector_bins[1][b].mutual_mean, bad += worse.selector_bins[0][b].mutual_mean,
        repaired += fixed.selector_bins[0][b].mutual_mean;
  std::printf("structure counterparts: true poses %.1f, reference off by 0.15 m %.1f, refined %.1f\n", clean, bad, repaired);
  EXPECT_LT(bad, 0.8 * clean);
  EXPECT_GT(repaired, 0.9 * clean);
  // A reference with the wrong number of poses, or an unknown selector, is an error naming it.
  poses.pop_back();
  EXPECT_THROW(run_displacement_bench(root.string(), "20", poses, {"gicp"}, {}, {}, cfg), Error);
  poses.push_back(poses.back());
  EXPECT_THROW(run_displacement_bench(root.string(), "20", poses, {}, {"corners"}, {}, cfg), Error);
}

// Pseudo ground truth on a simulated sequence: chained GICP refined pair by pair stays within centimetres
// of the true poses; the refinement is what the poses end with.
TEST(PseudoGroundTruth, TracksASimulatedSequence) {
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.frames = 12;
  auto sim = ScanSimulator::procedural(cfg);
  const auto& T = sim->route().T_w_lidar;
  std::size_t loads = 0;
  PseudoGroundTruthConfig refined;
  refined.refine_pairs = true;
  const PseudoGroundTruth pg = pseudo_ground_truth(
      T.size(), [&](std::size_t i) { return ++loads, sim->render(i); }, refined);
  ASSERT_EQ(pg.poses.size(), T.size());
  EXPECT_EQ(loads, 2 * T.size());
  EXPECT_EQ(pg.refined + pg.kept_chained, int(T.size()) - 1);
  double worst_step = 0;
  for (std::size_t i = 1; i < T.size(); ++i) {
    const Pose e = relative_pose(T[i - 1], T[i]).inverse() * relative_pose(pg.poses[i - 1], pg.poses[i]);
    worst_step = std::max(worst_step, e.translation().norm());
  }
  const Pose end = relative_pose(T.front(), T.back()).inverse() * pg.poses.back();
  std::printf("pseudo gt, 12 simulated frames: worst step %.4f m, end %.4f m over %.1f m\n", worst_step,
              end.translation().norm(), (T.back().translation() - T.front().translation()).norm());
  EXPECT_LT(worst_step, 0.05);
  EXPECT_LT(end.translation().norm(), 0.15);
  EXPECT_THROW(pseudo_ground_truth(0, [&](std::size_t i) { return sim->render(i); }, PseudoGroundTruthConfig{}), Error);
}

// A chain from elsewhere (an odometry's LiDAR poses, here the simulator's own offset by a pose) replaces the
// GICP chaining: without the refinement no scan is read and the poses are the chain's, relative to its first.
TEST(PseudoGroundTruth, TakesAChainFromAnOdometry) {
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.frames = 6;
  auto sim = ScanSimulator::procedural(cfg);
  Pose offset = Pose::Identity();
  offset.translation() = Eigen::Vector3d(3, -2, 1);
  offset.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Pose> chain;
  for (const Pose& T : sim->route().T_w_lidar) chain.push_back(offset * T);
  std::size_t loads = 0;
  auto scan = [&](std::size_t i) { return ++loads, sim->render(i); };
  const PseudoGroundTruth pg = pseudo_ground_truth(chain.size(), scan, PseudoGroundTruthConfig{}, {}, &chain);
  EXPECT_EQ(loads, 0u);
  EXPECT_EQ(pg.refined + pg.kept_chained, 0);
  ASSERT_EQ(pg.poses.size(), chain.size());
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const Pose e = relative_pose(chain.front(), chain[i]).inverse() * pg.poses[i];
    EXPECT_LT(e.translation().norm(), 1e-9) << i;
    EXPECT_LT(Eigen::AngleAxisd(e.linear()).angle(), 1e-9) << i;
  }
  chain.pop_back();
  EXPECT_THROW(pseudo_ground_truth(6, scan, PseudoGroundTruthConfig{}, {}, &chain), Error);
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
