// sp_odom's run writer (pipeline/run_writer.hpp): every frame is on disk as soon as it is written, and the
// summary carries the pipeline's counters.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.hpp"
#include "data/kitti_io.hpp"
#include "pipeline/run_writer.hpp"

namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST(RunWriter, FramesAreOnDiskAsTheyAreWritten) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sp_test_run_writer";
  std::filesystem::remove_all(dir);
  sp::RunWriter out(dir.string(), {"42", "cv", 3}, "frontend: cv\n");
  EXPECT_EQ(lines_of((dir / "42_config.yaml").string()), std::vector<std::string>{"frontend: cv"});

  sp::FrameResult r;
  r.front_end = sp::FrontEndStatus::tracked;
  r.map_points = 1234;
  r.widened = true;
  sp::BinReadStats read;
  read.dropped_non_finite = 2;
  sp::Pose T = sp::Pose::Identity();
  T.translation() = Eigen::Vector3d(1.5, -2, 0.25);
  out.write_frame(0, 0.0, sp::Pose::Identity(), r, read);
  out.write_frame(3, 0.3, T, r, read);
  // Read while the writer is open: nothing waits for the end of the run.
  const std::vector<sp::Pose> poses = sp::read_poses((dir / "42.txt").string());
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_NEAR(poses[1].translation().x(), 1.5, 1e-9);
  EXPECT_EQ(sp::read_frame_indices((dir / "42_frames.txt").string()), (std::vector<std::size_t>{0, 3}));
  const std::vector<std::string> diag = lines_of((dir / "42_diagnostics.tsv").string());
  ASSERT_EQ(diag.size(), 3u);  // header + 2 frames
  EXPECT_EQ(diag[2].substr(0, 10), "3\t0\ttracke");
  EXPECT_NE(diag[2].find("\twide\t1234\t"), std::string::npos) << diag[2];
  EXPECT_EQ(out.dropped_points(), 4u);
  EXPECT_EQ(out.map_points_max(), 1234u);

  sp::PipelineConfig cfg;
  cfg.frontend = "cv";
  const sp::OdometryPipeline pipeline(cfg, 3);
  out.write_summary(pipeline, 2.5);
  std::ifstream in(dir / "42_summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["sequence"], "42");
  EXPECT_EQ(summary["skip"], 3);
  EXPECT_EQ(summary["dropped_non_finite_points"], 4);
  EXPECT_EQ(summary["map_points_max"], 1234);
  EXPECT_DOUBLE_EQ(summary["wall_s"].get<double>(), 2.5);
  EXPECT_TRUE(summary["stages"].contains("map_refine"));
  std::filesystem::remove_all(dir);
}

TEST(RunWriter, AnUnwritableDirectoryIsAnErrorNamingIt) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sp_test_run_writer_file";
  std::ofstream(file) << "not a directory";
  try {
    sp::RunWriter out((file / "sub").string(), {"00", "cv", 1}, "");
    FAIL() << "a directory below a file must be an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("sp_test_run_writer_file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(RunWriter, TumPosesCarryTheFramesTimeStamps) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sp_test_run_writer_tum";
  std::filesystem::remove_all(dir);
  sp::RunWriter out(dir.string(), {"07", "cv", 5, sp::PoseFormat::tum}, "");
  sp::Pose T = sp::Pose::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.5, 0.25, 7.0);
  out.write_frame(0, 0.0, sp::Pose::Identity(), sp::FrameResult{}, sp::BinReadStats{});
  out.write_frame(5, 0.518, T, sp::FrameResult{}, sp::BinReadStats{});
  const std::string poses = (dir / "07.txt").string();
  EXPECT_EQ(sp::detect_pose_format(poses), sp::PoseFormat::tum);
  const sp::StampedPoses read = sp::read_tum_poses(poses);
  ASSERT_EQ(read.poses.size(), 2u);
  EXPECT_DOUBLE_EQ(read.times[1], 0.518);
  EXPECT_NEAR((read.poses[1].matrix() - T.matrix()).cwiseAbs().maxCoeff(), 0.0, 1e-8);
  std::filesystem::remove_all(dir);
}
