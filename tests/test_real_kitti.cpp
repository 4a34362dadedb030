// The real KITTI fixtures of ../shared/kitti (skipped when absent): the scans load, and the ground truth
// converted to the LiDAR frame aligns them.
#include <gtest/gtest.h>

#include "data/frames.hpp"
#include "data/rings.hpp"
#include "data/sequence.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

class RealKitti : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = test::shared_kitti_root();
    if (root_.empty()) GTEST_SKIP() << "../shared/kitti not present";
  }
  std::string root_;
};

TEST_F(RealKitti, ScansLoadWithKittiShape) {
  KittiSequence s(root_, "00");
  ASSERT_EQ(s.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    BinReadStats st;
    const PointCloud c = s.cloud(i, &st);
    EXPECT_GT(c.size(), 120000u);
    EXPECT_LT(c.size(), 130000u);
    EXPECT_EQ(st.dropped_non_finite, 0u);
    EXPECT_EQ(split_rings_by_azimuth(c).ring_count, 64);
  }
  EXPECT_TRUE(s.has_calib());
  EXPECT_NEAR(s.time(1) - s.time(0), 0.1, 0.01);
}

TEST_F(RealKitti, GroundTruthAlignsTheScans) {
  KittiSequence s(root_, "00");
  const auto semantic = read_poses(std::string(SP_SHARED_DIR) + "/kitti/semantic_kitti_poses/00.txt");
  const auto T = lidar_poses_from_camera({semantic[0], semantic[1], semantic[2]}, s.Tr());
  const PointCloud c0 = s.cloud(0), c2 = s.cloud(2);
  const Pose T02 = relative_pose(T[0], T[2]);
  // The car drives forward along LiDAR x, about 0.67 + 0.70 m over two frames.
  EXPECT_GT(T02.translation().x(), 1.2);
  EXPECT_LT(std::abs(T02.translation().y()), 0.1);
  EXPECT_LT(std::abs(T02.translation().z()), 0.1);
  auto above = [](const PointCloud& c) {
    PointCloud out;
    for (const auto& p : c)
      if (p.z > -1.2f) out.push_back(p);
    return out;
  };
  const double good = test::median_nn_distance(above(c0), above(c2), T02, 10);
  Pose off = T02;
  off.translation().y() += 0.3;
  const double bad = test::median_nn_distance(above(c0), above(c2), off, 10);
  EXPECT_LT(good, 0.06);
  EXPECT_GT(bad, good + 0.08);

  // The official ground truth also moves forward (its start is known to step ~0.86 m a frame).
  ASSERT_TRUE(s.has_ground_truth());
  const Pose T01 = relative_pose(s.gt_lidar(0), s.gt_lidar(1));
  EXPECT_NEAR(T01.translation().x(), 0.86, 0.05);
}

}  // namespace
}  // namespace sp
