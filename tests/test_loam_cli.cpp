// The sp_odom interface contract: DIR/NN.txt (devkit lines, first pose identity, one per processed frame),
// DIR/NN_frames.txt (original frame indices), DIR/NN_config.yaml, exit 0; bad input exits non-zero.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_helpers.hpp"

namespace {

namespace fs = std::filesystem;

int run(const std::string& args) {
  const std::string cmd = std::string(SP_ODOM_BIN) + " " + args + " --quiet > /dev/null 2>&1";
  return WEXITSTATUS(std::system(cmd.c_str()));
}

std::vector<std::vector<double>> read_rows(const fs::path& path) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    std::vector<double> row;
    for (double v; ss >> v;) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

class LoamCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("sp_loam_cli_" + std::to_string(::getpid()));
    sp::test::simulate_short_sequence(root_, "07", "urban", 12);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
};
fs::path LoamCli::root_;

}  // namespace

TEST_F(LoamCli, WritesDevkitPosesAndFrameIndices) {
  const fs::path out = root_ / "out";
  ASSERT_EQ(run("--kitti-root " + root_.string() + " --seq 07 --frontend loam --skip 2 --first 1 --last 9 --output " +
                out.string()),
            0);
  const auto poses = read_rows(out / "07.txt");
  ASSERT_EQ(poses.size(), 5u);
  for (const auto& row : poses) EXPECT_EQ(row.size(), 12u);
  const double identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(poses[0][std::size_t(k)], identity[k], 1e-9);
  EXPECT_GT(poses.back()[11], 1.0);  // camera z is forward: the car drove ahead
  const auto frames = read_rows(out / "07_frames.txt");
  ASSERT_EQ(frames.size(), 5u);
  for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(frames[k], std::vector<double>{double(1 + 2 * k)});
  EXPECT_TRUE(fs::exists(out / "07_config.yaml"));
  ASSERT_TRUE(fs::exists(out / "07_summary.json"));
  // Every frame after the first was refined against the map, each in two steps on this street's ground.
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(out / "07_summary.json"));
  EXPECT_EQ(summary.at("two_step_frames").get<int>(), 4);
  // The effective config is a valid config again.
  EXPECT_EQ(run("--kitti-root " + root_.string() + " --seq 07 --last 1 --frontend cv --output " +
                (root_ / "out2").string() + " --config " + (out / "07_config.yaml").string()), 0);
}

TEST_F(LoamCli, BadInputFails) {
  const std::string root = "--kitti-root " + root_.string();
  // Weights that are not a weight file: rejected before any output.
  const fs::path bad_weights = root_ / "bad.safetensors";
  std::ofstream(bad_weights) << "not a weight file";
  EXPECT_NE(run(root + " --seq 07 --frontend stickypillars --weights " + bad_weights.string() + " --output " +
                (root_ / "sp").string()),
            0);
  EXPECT_FALSE(fs::exists(root_ / "sp" / "07.txt"));
  EXPECT_NE(run(root + " --seq 07 --frontend stickypillars --weights " + (root_ / "none.safetensors").string()), 0);
  EXPECT_NE(run(root + " --frontend loam --seq 08"), 0);
  EXPECT_NE(run(root + " --frontend loam --seq 07 --first 50"), 0);
  EXPECT_NE(run(root + " --frontend loam --seq 07 --skip 0"), 0);
  EXPECT_NE(run(root + " --frontend loam --seq 07 --config " + (root_ / "missing.yaml").string()), 0);
  EXPECT_NE(run("--kitti-root " + (root_ / "nothing").string() + " --frontend loam --seq 07"), 0);
}
