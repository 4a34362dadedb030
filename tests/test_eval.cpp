// The evaluation: the devkit metric on analytic cases, ATE / RPE, frame-skip inputs, the registration
// protocol, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/error.hpp"
#include "data/kitti_io.hpp"
#include "evaluation/evaluate.hpp"
#include "evaluation/registration_protocol.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

using test::temp_dir;

// Camera-frame straight drive along z, `step` metres a frame.
std::vector<Pose> straight(int n, double step = 1.0) {
  std::vector<Pose> p;
  for (int i = 0; i < n; ++i) {
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(0, 0, step * i);
    p.push_back(T);
  }
  return p;
}

TEST(KittiMetric, PerfectEstimateHasZeroError) {
  const auto gt = straight(1200);
  const auto s = summarize(sequence_errors(gt, gt));
  EXPECT_GT(s.segments, 500);
  EXPECT_DOUBLE_EQ(s.t_rel, 0.0);
  EXPECT_DOUBLE_EQ(s.r_rel, 0.0);
}

TEST(KittiMetric, ScaledTrajectoryGivesTheScaleError) {
  const auto gt = straight(1000);
  std::vector<Pose> res = gt;
  const double scale = 1.02;
  for (auto& T : res) T.translation() *= scale;
  const auto errors = sequence_errors(gt, res);
  // With 1 m steps the strict rule ends a segment of `len` after len + 1 m: t_err = 0.02 (len + 1) / len.
  double expected = 0;
  for (const auto& e : errors) {
    EXPECT_NEAR(e.t_err, 0.02 * (e.length + 1) / e.length, 1e-9);
    EXPECT_NEAR(e.r_err, 0.0, 1e-12);
    expected += 0.02 * (e.length + 1) / e.length;
  }
  const auto s = summarize(errors);
  EXPECT_NEAR(s.t_rel, 100.0 * expected / errors.size(), 1e-9);
  EXPECT_NEAR(s.t_rel, 2.0, 0.03);
}

TEST(KittiMetric, ConstantYawRateErrorGivesTheKnownRotationError) {
  const auto gt = straight(1000);
  std::vector<Pose> res = gt;
  const double w = 1e-4;  // rad of extra yaw a frame (about camera y)
  for (std::size_t i = 0; i < res.size(); ++i) res[i].linear() = Eigen::AngleAxisd(w * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto errors = sequence_errors(gt, res);
  for (const auto& e : errors) EXPECT_NEAR(e.r_err, w * (e.length + 1) / e.length, 1e-9);
  // r_rel in deg / 100 m: about w * 180/pi * 100 for 1 m steps.
  EXPECT_NEAR(summarize(errors).r_rel, w * 180.0 / M_PI * 100.0, 0.01);
}

TEST(KittiMetric, StrictLastFrameRuleSkipsShortEnds) {
  // 101 frames span exactly 100 m: no frame lies strictly beyond 100 m, so no segment.
  EXPECT_EQ(sequence_errors(straight(101), straight(101)).size(), 0u);
  // One more frame: exactly one 100 m segment (starting at frame 0).
  const auto e = sequence_errors(straight(102), straight(102));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].first_frame, 0);
  EXPECT_EQ(e[0].length, 100.0);
  EXPECT_NEAR(e[0].speed, 100.0 / (0.1 * 102), 1e-9);
  EXPECT_EQ(last_frame_from_segment_length(trajectory_distances(straight(102)), 0, 100.0), 101);
  // Segments start every 10th frame only.
  const auto many = sequence_errors(straight(250), straight(250));
  for (const auto& s : many) EXPECT_EQ(s.first_frame % 10, 0);
  EXPECT_THROW(sequence_errors(straight(10), straight(11)), Error);
}

// A real estimate with real drift: ORB-SLAM2 (stereo) on KITTI 00, whose devkit figures are published
// (t_rel 0.70 %, r_rel 0.25 deg/100 m). Skipped without ../shared.
TEST(KittiMetric, AgreesWithTheDevkitOnOrbSlam2) {
  const std::string root = test::shared_kitti_root();
  if (root.empty()) GTEST_SKIP() << "../shared/kitti not present";
  const auto in = load_evaluation_input(root + "/poses/00.txt", root + "/results/00/orb_slam2.txt");
  const Evaluation e = evaluate(in);
  EXPECT_NEAR(e.kitti.t_rel, 0.70, 0.005);
  EXPECT_NEAR(e.kitti.r_rel, 0.25, 0.005);
  EXPECT_EQ(e.frames, 4541);
}

TEST(TrajectoryMetrics, AteAlignsAndRpeMeasuresSteps) {
  const auto gt = straight(200);
  std::vector<Pose> res;
  Pose offset = Pose::Identity();
  offset.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  offset.translation() = Eigen::Vector3d(5, -1, 2);
  for (const auto& T : gt) res.push_back(offset * T);
  EXPECT_LT(absolute_trajectory_error(gt, res).translation.rmse, 1e-9);  // a rigid offset is aligned away
  EXPECT_LT(relative_pose_error(gt, res).translation.max, 1e-9);
  // 5 cm too long a step: RPE 0.05 m per step, ATE grows with the drift.
  std::vector<Pose> longer = straight(200, 1.05);
  const auto rpe = relative_pose_error(gt, longer);
  EXPECT_NEAR(rpe.translation.mean, 0.05, 1e-9);
  EXPECT_GT(absolute_trajectory_error(gt, longer).translation.max, 1.0);
  EXPECT_NEAR(error_stats({1, 2, 3, 4}).median, 2.5, 1e-12);
  EXPECT_NEAR(error_stats({3, 4}).rmse, std::sqrt(12.5), 1e-12);
}

// TUM results (sp_odom --format tum) evaluate as their KITTI twins: line by line (or by --frames) against
// KITTI ground truth, by time stamp against TUM ground truth (a subset of the stamps is a frame-skip run).
TEST(Evaluate, TumResultsMatchTheirKittiTwins) {
  const auto dir = temp_dir("tum");
  const auto gt = straight(900);
  const auto res = straight(900, 1.01);  // 1 % too long a step: t_rel 1 %
  write_poses((dir / "gt.txt").string(), gt);
  write_poses((dir / "res.txt").string(), res);
  {
    PoseFileWriter tum((dir / "res.tum").string(), PoseFormat::tum), tum_gt((dir / "gt.tum").string(), PoseFormat::tum),
        tum_skip((dir / "skip.tum").string(), PoseFormat::tum);
    for (std::size_t i = 0; i < gt.size(); ++i) {
      const double t = 0.1036 * double(i);  // KITTI's stamps are not exactly 0.1 s apart
      tum.write(res[i], t);
      tum_gt.write(gt[i], t);
      if (i % 3 == 0) tum_skip.write(res[i], t + 0.002);  // within the association's 10 ms
    }
  }
  const Evaluation kitti = evaluate(load_evaluation_input((dir / "gt.txt").string(), (dir / "res.txt").string()));
  EXPECT_NEAR(kitti.kitti.t_rel, 1.0, 0.01);
  const Evaluation tum = evaluate(load_evaluation_input((dir / "gt.txt").string(), (dir / "res.tum").string()));
  EXPECT_NEAR(tum.kitti.t_rel, kitti.kitti.t_rel, 1e-6);
  const Evaluation stamped = evaluate(load_evaluation_input((dir / "gt.tum").string(), (dir / "res.tum").string()));
  EXPECT_NEAR(stamped.kitti.t_rel, kitti.kitti.t_rel, 1e-6);
  const EvaluationInput skip = load_evaluation_input((dir / "gt.tum").string(), (dir / "skip.tum").string());
  EXPECT_EQ(skip.delta, 3);
  ASSERT_EQ(skip.frames.size(), 300u);
  EXPECT_EQ(skip.frames[7], 21u);
  EXPECT_NEAR(evaluate(skip).kitti.t_rel, 1.0, 0.02);
  // A forced format that the file is not, and a stamp without a ground-truth counterpart, name the file.
  EXPECT_THROW(load_evaluation_input((dir / "gt.txt").string(), (dir / "res.txt").string(), "", PoseFormat::tum), Error);
  test::write_file(dir / "late.tum", "0 0 0 0 0 0 0 1\n500 0 0 1 0 0 0 1\n");
  try {
    load_evaluation_input((dir / "gt.tum").string(), (dir / "late.tum").string());
    FAIL() << "a stamp beyond the ground truth must be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("late.tum: pose 2 at t = 500"), std::string::npos) << e.what();
  }
}

TEST(Evaluate, FrameSkipResultsUseTheGroundTruthOfTheirFrames) {
  const auto dir = temp_dir("skip");
  const auto gt = straight(900);
  std::vector<Pose> res;
  std::ofstream frames(dir / "f.txt");
  for (std::size_t i = 0; i < gt.size(); i += 3) {
    res.push_back(gt[i]);
    frames << i << "\n";
  }
  frames.close();
  write_poses((dir / "gt.txt").string(), gt);
  write_poses((dir / "res.txt").string(), res);
  const auto in = load_evaluation_input((dir / "gt.txt").string(), (dir / "res.txt").string(), (dir / "f.txt").string());
  EXPECT_EQ(in.delta, 3);
  ASSERT_EQ(in.gt.size(), 300u);
  EXPECT_TRUE(in.gt[10].isApprox(gt[30]));
  const Evaluation e = evaluate(in);
  EXPECT_NEAR(e.kitti.t_rel, 0.0, 1e-9);
  ASSERT_GT(e.segments.size(), 0u);
  // Segment speeds use 0.3 s a step (the devkit's len / (period * frames), 100 m ending after 34 steps);
  // first frames are reported in original numbering.
  EXPECT_EQ(e.segments.front().length, 100.0);
  EXPECT_NEAR(e.segments.front().speed, 100.0 / (0.3 * 35), 1e-9);
  EXPECT_EQ(e.segments[1].first_frame % 30, 0);
  const auto j = nlohmann::json::parse(evaluation_json(e));
  EXPECT_TRUE(j["t_rel"].is_number());
  EXPECT_TRUE(j["r_rel"].is_number());
  EXPECT_EQ(j["segments"].get<int>(), e.kitti.segments);
}

TEST(Evaluate, BadInputIsRejectedWithFileNames) {
  const auto dir = temp_dir("bad");
  write_poses((dir / "gt.txt").string(), straight(20));
  write_poses((dir / "res.txt").string(), straight(19));
  auto msg = [&](const std::string& frames) {
    try {
      load_evaluation_input((dir / "gt.txt").string(), (dir / "res.txt").string(), frames);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("").find("res.txt: 19 poses"), std::string::npos) << msg("");
  std::ofstream(dir / "f1.txt") << "0\n1\n";
  EXPECT_NE(msg((dir / "f1.txt").string()).find("2 frame indices for 19 poses"), std::string::npos);
  std::ofstream f2(dir / "f2.txt");
  for (int i = 0; i < 19; ++i) f2 << (i < 10 ? i : i + 1) << "\n";
  f2.close();
  EXPECT_NE(msg((dir / "f2.txt").string()).find("frame step changes"), std::string::npos) << msg((dir / "f2.txt").string());
  std::ofstream f3(dir / "f3.txt");
  for (int i = 0; i < 19; ++i) f3 << 5 * i << "\n";
  f3.close();
  EXPECT_NE(msg((dir / "f3.txt").string()).find("beyond the 20 poses"), std::string::npos);
  std::ofstream(dir / "f4.txt") << "0\nx\n";
  EXPECT_NE(msg((dir / "f4.txt").string()).find("f4.txt:2"), std::string::npos);
}

TEST(RegistrationProtocol, ChordalAngleEqualsGeodesicAngle) {
  for (int k = 0; k < 200; ++k) {
    const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const Eigen::Matrix3d Rg = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    EXPECT_NEAR(rotation_error_chordal(R, Rg), rotation_angle(R.transpose() * Rg), 1e-7);
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(rotation_error_chordal(R, Eigen::Matrix3d::Identity()), 0.1, 1e-12);
}

TEST(RegistrationProtocol, PairSelectionOnAHandMadeTrajectory) {
  // 1 m steps along z for 100 frames: source 0 has targets 1..5, source 30 has 25..35 without itself.
  const auto gt = straight(100);
  const auto pairs = select_registration_pairs(gt, 30, 5.0);
  std::vector<std::size_t> t0, t30;
  for (const auto& p : pairs) {
    if (p.source == 0) t0.push_back(p.target);
    if (p.source == 30) t30.push_back(p.target);
    EXPECT_EQ(p.source % 30, 0u);
  }
  EXPECT_EQ(t0, (std::vector<std::size_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(t30, (std::vector<std::size_t>{25, 26, 27, 28, 29, 31, 32, 33, 34, 35}));
  EXPECT_EQ(pairs.size(), 5u + 10 + 10 + 10);
  // Skipping the first frames (the paper drops the first 500 of 08).
  for (const auto& p : select_registration_pairs(gt, 30, 5.0, 40)) EXPECT_GE(std::min(p.source, p.target), 40u);
  const auto s = summarize_registration({{1.0, 0.5, 10, true}, {6.0, 0.1, 20, true}, {0, 0, 30, false}});
  EXPECT_NEAR(s.recall, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.rot_mean, 3.5, 1e-12);
  EXPECT_NEAR(s.rot_max, 6.0, 1e-12);
  EXPECT_NEAR(s.time_mean_ms, 20.0, 1e-12);
  EXPECT_EQ(s.refused, 1);
}

TEST(SpEvalCli, WritesJsonErrorsAndPlots) {
  const auto dir = temp_dir("cli");
  const auto gt = straight(400);
  std::vector<Pose> res = gt;
  for (auto& T : res) T.translation() *= 1.01;
  write_poses((dir / "gt.txt").string(), gt);
  write_poses((dir / "res.txt").string(), res);
  const std::string cmd = std::string(SP_EVAL_BIN) + " --gt " + (dir / "gt.txt").string() + " --result " +
                          (dir / "res.txt").string() + " --json " + (dir / "o.json").string() + " --plots " +
                          (dir / "plots").string() + " --errors " + (dir / "err.txt").string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "o.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["t_rel"].get<double>(), 1.0, 0.02);
  EXPECT_NEAR(j["r_rel"].get<double>(), 0.0, 1e-9);
  EXPECT_GT(j["segments"].get<int>(), 10);
  for (const char* f : {"trajectory.svg", "tl.svg", "rl.svg", "ts.svg", "rs.svg", "index.html"})
    EXPECT_TRUE(std::filesystem::exists(dir / "plots" / f)) << f;
  std::ifstream e(dir / "err.txt");
  int first;
  double r, t, len, speed;
  ASSERT_TRUE(bool(e >> first >> r >> t >> len >> speed));
  EXPECT_EQ(first, 0);
  EXPECT_NEAR(t, 0.0101, 1e-4);
  // Mismatched files exit non-zero.
  const std::string bad = std::string(SP_EVAL_BIN) + " --gt " + (dir / "gt.txt").string() + " --result " +
                          (dir / "err.txt").string() + " 2> /dev/null > /dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
}

}  // namespace
}  // namespace sp
