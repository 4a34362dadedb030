// What an odometry-and-mapping user takes home beside the poses, end to end through sp_odom: the saved map
// lies on the world's surfaces, the saved scans at their refined poses, TUM poses carry times.txt's stamps,
// an interrupted run leaves a complete map file; and the point-cloud files round-trip.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "common/kdtree.hpp"
#include "data/cloud_file.hpp"
#include "data/elevation_correction.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "data/sequence.hpp"
#include "mapping/point_map.hpp"
#include "process_helpers.hpp"
#include "sim_helpers.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 30;

int run_odom(const std::string& args) {
  const std::string cmd = std::string(SP_ODOM_BIN) + " " + args + " --quiet > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The median distance from each point of `cloud` to the nearest point of `reference`.
double median_distance(const sp::PointCloud& cloud, const sp::KdTree& reference) {
  std::vector<float> d;
  d.reserve(cloud.size());
  for (const sp::PointXYZI& p : cloud) {
    std::size_t index;
    float sq;
    reference.knn(p.xyz(), 1, &index, &sq);
    d.push_back(std::sqrt(sq));
  }
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return d[d.size() / 2];
}

class MapOutput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("sp_map_output_" + std::to_string(::getpid()));
    sp::test::simulate_short_sequence(root_, "07", "urban", kFrames);
    // The world's surfaces as the scans sample them: every scan (its elevation artefact undone, as the
    // pipeline does) at its ground-truth pose, in the camera frame of the poses (p_out = P_k Tr p).
    const sp::KittiSequence seq(root_.string(), "07");
    const std::vector<sp::Pose> gt = sp::read_poses((root_ / "poses" / "07.txt").string());
    for (std::size_t k = 0; k < seq.size(); ++k) {
      sp::PointCloud scan = seq.cloud(k);
      sp::correct_elevation(scan, 0.205);
      const sp::PointCloud at_truth = sp::transformed(scan, gt[k] * seq.Tr());
      truth_.insert(truth_.end(), at_truth.begin(), at_truth.end());
    }
    truth_tree_.build(truth_);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
  static sp::PointCloud truth_;
  static sp::KdTree truth_tree_;
};
fs::path MapOutput::root_;
sp::PointCloud MapOutput::truth_;
sp::KdTree MapOutput::truth_tree_;

}  // namespace

TEST_F(MapOutput, TheSavedMapAndScansLieOnTheWorldsSurfaces) {
  const fs::path out = root_ / "run";
  ASSERT_EQ(run_odom("--kitti-root " + root_.string() + " --seq 07 --output " + out.string() + " --save-map " +
                     (out / "map.pcd").string() + " --save-scans " + (out / "scans").string() + " --format tum"),
            0);
  const sp::PointCloud map = sp::read_cloud((out / "map.pcd").string());
  ASSERT_GT(map.size(), 20000u);
  EXPECT_FALSE(fs::exists(out / "map.pcd.partial"));
  const double on_surfaces = median_distance(map, truth_tree_);
  EXPECT_LT(on_surfaces, 0.05) << "median distance of the saved map to the ground-truth map";
  // The measure sees a wrong pose: the same map 0.3 m higher (camera y points down) lies off the ground.
  sp::PointCloud shifted = map;
  for (sp::PointXYZI& p : shifted) p.y -= 0.3f;
  EXPECT_GT(median_distance(shifted, truth_tree_), 0.15);

  // A saved scan is the whole scan at its refined pose: on the surfaces too.
  const sp::PointCloud last = sp::read_cloud((out / "scans" / "000029.pcd").string());
  const sp::KittiSequence seq(root_.string(), "07");
  EXPECT_EQ(last.size(), seq.cloud(29).size());
  EXPECT_LT(median_distance(last, truth_tree_), 0.05);

  // sp_eval draws the map under the trajectories (map.png beside map.svg) from the TUM poses.
  const std::string eval = std::string(SP_EVAL_BIN) + " --gt " + (root_ / "poses" / "07.txt").string() + " --result " +
                           (out / "07.txt").string() + " --plots " + (out / "plots").string() + " --map " +
                           (out / "map.pcd").string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(eval.c_str()), 0);
  std::ifstream png(out / "plots" / "map.png", std::ios::binary);
  char signature[8] = {};
  png.read(signature, 8);
  EXPECT_EQ(std::string(signature + 1, 3), "PNG");
  std::ifstream svg(out / "plots" / "map.svg");
  const std::string svg_text{std::istreambuf_iterator<char>(svg), std::istreambuf_iterator<char>()};
  EXPECT_NE(svg_text.find("href=\"map.png\""), std::string::npos);

  // TUM poses: times.txt's stamps, the first pose the identity.
  const sp::StampedPoses poses = sp::read_tum_poses((out / "07.txt").string());
  ASSERT_EQ(poses.poses.size(), std::size_t(kFrames));
  EXPECT_NEAR(poses.times[17], seq.time(17), 1e-9);
  EXPECT_TRUE(poses.poses[0].isApprox(sp::Pose::Identity(), 1e-9));
}

TEST_F(MapOutput, AnInterruptedRunLeavesACompleteMap) {
  const fs::path out = root_ / "interrupted";
  fs::create_directories(out);
  const std::string map = (out / "map.ply").string();
  const pid_t pid = sp::test::spawn_logged({SP_ODOM_BIN, "--kitti-root", root_.string(), "--seq", "07", "--output",
                                            out.string(), "--save-map", map, "--quiet"},
                                           (out / "log.txt").string());
  // Poll (a guard of at most 120 s, not a timing assertion) until 5 frames are written, then interrupt.
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 12000 && !exited; ++i) {
    std::ifstream frames(out / "07_frames.txt");
    if (std::count(std::istreambuf_iterator<char>(frames), std::istreambuf_iterator<char>(), '\n') >= 5) break;
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
    ::usleep(10000);
  }
  ASSERT_FALSE(exited) << "sp_odom ended before it could be interrupted";
  ::kill(pid, SIGINT);
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const sp::PointCloud saved = sp::read_cloud(map);
  EXPECT_GT(saved.size(), 5000u);
  EXPECT_FALSE(fs::exists(map + ".partial"));
  EXPECT_LT(median_distance(saved, truth_tree_), 0.05);
}

TEST(PointMap, KeepsTheFirstPointOfEachVoxelAndNeverEvicts) {
  sp::PointCloud scan;
  for (int i = 0; i < 100; ++i) scan.push_back({0.05f * float(i), 1.0f, 0.0f, 0.25f});  // 5 m, 0.05 m apart
  sp::PointMap map(0.2);
  map.insert(scan, sp::Pose::Identity());
  EXPECT_EQ(map.size(), 25u);  // 5 m of 0.2 m voxels
  EXPECT_EQ(map.points().front().intensity, 0.25f);
  map.insert(scan, sp::Pose::Identity());  // seen again from the same pose: nothing new
  EXPECT_EQ(map.size(), 25u);
  sp::Pose far = sp::Pose::Identity();
  far.translation() = Eigen::Vector3d(2000.0, 0.0, 0.0);  // km away: kept beside, not instead
  map.insert(scan, far);
  EXPECT_EQ(map.size(), 50u);
  EXPECT_NEAR(map.points().back().x, 2000.0 + 4.8, 1e-3);  // the last voxel's first point (i = 96)
  EXPECT_THROW(sp::PointMap(0.0), sp::Error);
}

TEST(CloudFile, RoundTripsPcdAndPlyAndNamesBadFiles) {
  const fs::path dir = fs::temp_directory_path() / ("sp_cloud_file_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const sp::PointCloud cloud = {{1.5f, -2.25f, 3.f, 0.5f}, {-40.f, 0.125f, 7.75f, 0.f}, {1e3f, 2e3f, -5.f, 1.f}};
  for (const char* name : {"c.pcd", "c.PLY"}) {
    const std::string path = (dir / name).string();
    sp::write_cloud(path, cloud);
    const sp::PointCloud back = sp::read_cloud(path);
    ASSERT_EQ(back.size(), cloud.size()) << name;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      EXPECT_EQ(back[i].xyz(), cloud[i].xyz()) << name;
      EXPECT_EQ(back[i].intensity, cloud[i].intensity) << name;
    }
  }
  EXPECT_THROW(sp::write_cloud((dir / "c.xyz").string(), cloud), sp::Error);
  try {
    sp::read_cloud((dir / "missing.pcd").string());
    FAIL() << "a missing file must be an error";
  } catch (const sp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.pcd"), std::string::npos) << e.what();
  }
  // A directory that cannot be created names the file.
  std::ofstream(dir / "file") << "x";
  EXPECT_THROW(sp::write_cloud((dir / "file" / "m.pcd").string(), cloud), sp::Error);
  fs::remove_all(dir);
}
