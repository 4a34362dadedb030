// KITTI readers and writers: round trips and every kind of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/error.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

using test::temp_dir;
using test::write_file;

PointCloud sample_cloud() {
  return {{1.f, 2.f, 3.f, 0.5f}, {-4.25f, 0.125f, -1.7f, 0.f}, {80.f, -30.f, 2.f, 1.f}};
}

// Expects `fn` to throw sp::Error whose message contains every one of `parts`.
template <class F>
void expect_error(F&& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    FAIL() << "no exception";
  } catch (const Error& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST(KittiIo, BinRoundTripIsExact) {
  const auto dir = temp_dir("bin");
  const PointCloud c = sample_cloud();
  write_velodyne_bin((dir / "a.bin").string(), c);
  EXPECT_EQ(std::filesystem::file_size(dir / "a.bin"), c.size() * 16);
  BinReadStats stats;
  const PointCloud r = read_velodyne_bin((dir / "a.bin").string(), BinFormat::xyzi, &stats);
  ASSERT_EQ(r.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(r[i].x, c[i].x);
    EXPECT_EQ(r[i].y, c[i].y);
    EXPECT_EQ(r[i].z, c[i].z);
    EXPECT_EQ(r[i].intensity, c[i].intensity);
  }
  EXPECT_EQ(stats.points_in_file, 3u);
  EXPECT_EQ(stats.dropped_non_finite, 0u);
}

TEST(KittiIo, ReadsXyzOnlyScans) {
  const auto dir = temp_dir("xyz");
  const float raw[6] = {1, 2, 3, 4, 5, 6};
  std::ofstream(dir / "x.bin", std::ios::binary).write(reinterpret_cast<const char*>(raw), sizeof raw);
  const PointCloud r = read_velodyne_bin((dir / "x.bin").string(), BinFormat::xyz);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1].x, 4.f);
  EXPECT_EQ(r[1].z, 6.f);
  EXPECT_EQ(r[1].intensity, 0.f);
}

TEST(KittiIo, RejectsTruncatedBin) {
  const auto dir = temp_dir("trunc");
  write_file(dir / "t.bin", std::string(37, '\0'));
  expect_error([&] { read_velodyne_bin((dir / "t.bin").string()); }, {"t.bin", "37", "multiple"});
  expect_error([&] { read_velodyne_bin((dir / "missing.bin").string()); }, {"missing.bin", "cannot open"});
}

TEST(KittiIo, DropsAndCountsNonFinitePoints) {
  const auto dir = temp_dir("nan");
  PointCloud c = sample_cloud();
  c.push_back({std::numeric_limits<float>::quiet_NaN(), 0, 0, 0});
  c.push_back({0, std::numeric_limits<float>::infinity(), 0, 0});
  c.push_back({0, 0, 0, std::numeric_limits<float>::quiet_NaN()});
  write_velodyne_bin((dir / "n.bin").string(), c);
  BinReadStats stats;
  const PointCloud r = read_velodyne_bin((dir / "n.bin").string(), BinFormat::xyzi, &stats);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(stats.points_in_file, 6u);
  EXPECT_EQ(stats.dropped_non_finite, 3u);
}

TEST(KittiIo, EmptyScanGivesEmptyCloud) {
  const auto dir = temp_dir("empty");
  write_file(dir / "e.bin", "");
  EXPECT_TRUE(read_velodyne_bin((dir / "e.bin").string()).empty());
}

TEST(KittiIo, CalibRoundTripAndErrors) {
  const auto dir = temp_dir("calib");
  Calibration c;
  c.Tr.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  c.Tr.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  c.P[0] << 700, 0, 600, 0, 0, 700, 180, 0, 0, 0, 1, 0;
  c.has_P[0] = true;
  write_calib((dir / "calib.txt").string(), c);
  const Calibration r = read_calib((dir / "calib.txt").string());
  EXPECT_TRUE(r.Tr.isApprox(c.Tr, 1e-12));
  EXPECT_TRUE(r.has_P[0]);
  EXPECT_FALSE(r.has_P[1]);
  EXPECT_DOUBLE_EQ(r.P[0](0, 2), 600.0);

  write_file(dir / "bad1.txt", "P0: 1 2 3\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_error([&] { read_calib((dir / "bad1.txt").string()); }, {"bad1.txt:1", "P0", "12"});
  write_file(dir / "bad2.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_error([&] { read_calib((dir / "bad2.txt").string()); }, {"bad2.txt", "Tr"});
  write_file(dir / "bad3.txt", "\nTr: 2 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_error([&] { read_calib((dir / "bad3.txt").string()); }, {"bad3.txt:2", "rigid"});
  write_file(dir / "bad4.txt", "Tr 1 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_error([&] { read_calib((dir / "bad4.txt").string()); }, {"bad4.txt:1"});
  write_file(dir / "bad5.txt", "Tr: 1 0 0 0 0 1 0 0 0 0 1 zero\n");
  expect_error([&] { read_calib((dir / "bad5.txt").string()); }, {"bad5.txt:1"});
}

TEST(KittiIo, PosesRoundTripAndErrors) {
  const auto dir = temp_dir("poses");
  std::vector<Pose> poses;
  for (int i = 0; i < 5; ++i) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.5 * i, -0.01 * i, 1.0 * i);
    poses.push_back(T);
  }
  write_poses((dir / "p.txt").string(), poses);
  const auto r = read_poses((dir / "p.txt").string());
  ASSERT_EQ(r.size(), poses.size());
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_TRUE(r[i].isApprox(poses[i], 1e-8));

  write_file(dir / "short.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  expect_error([&] { read_poses((dir / "short.txt").string()); }, {"short.txt:2", "12"});
  write_file(dir / "skew.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0.5 0 0 0 1 0 0 0 0 1 0\n");
  expect_error([&] { read_poses((dir / "skew.txt").string()); }, {"skew.txt:2", "orthonormal"});
  write_file(dir / "nan.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  expect_error([&] { read_poses((dir / "nan.txt").string()); }, {"nan.txt:1"});
}

TEST(KittiIo, TumPosesRoundTripDetectionAndErrors) {
  const auto dir = temp_dir("tum");
  PoseFileWriter w((dir / "p.tum").string(), PoseFormat::tum);
  std::vector<Pose> poses;
  for (int i = 0; i < 4; ++i) {
    Pose T = Pose::Identity();
    T.linear() = (Eigen::AngleAxisd(0.7 * i, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(-0.05 * i, Eigen::Vector3d::UnitX())).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.5 * i, -0.01 * i, 12.0 * i);
    poses.push_back(T);
    w.write(T, 0.1036 * i);
  }
  // A TUM file may begin with a comment (evo writes none, other tools a header).
  write_file(dir / "h.tum", "# timestamp tx ty tz qx qy qz qw\n1.5 1 2 3 0 0 0 1\n");
  EXPECT_EQ(detect_pose_format((dir / "p.tum").string()), PoseFormat::tum);
  EXPECT_EQ(detect_pose_format((dir / "h.tum").string()), PoseFormat::tum);
  write_poses((dir / "p.txt").string(), poses);
  EXPECT_EQ(detect_pose_format((dir / "p.txt").string()), PoseFormat::kitti);
  const StampedPoses r = read_tum_poses((dir / "p.tum").string());
  ASSERT_EQ(r.poses.size(), poses.size());
  for (std::size_t i = 0; i < r.poses.size(); ++i) {
    EXPECT_TRUE(r.poses[i].isApprox(poses[i], 1e-8)) << i;
    EXPECT_NEAR(r.times[i], 0.1036 * double(i), 1e-9);
  }
  EXPECT_EQ(pose_format_from_name("tum"), PoseFormat::tum);
  expect_error([&] { pose_format_from_name("euroc"); }, {"euroc", "kitti or tum"});
  write_file(dir / "seven.txt", "0 1 2 3 0 0 1\n");
  expect_error([&] { detect_pose_format((dir / "seven.txt").string()); }, {"seven.txt:1", "7 columns"});
  write_file(dir / "empty.txt", "# only a comment\n");
  expect_error([&] { detect_pose_format((dir / "empty.txt").string()); }, {"empty.txt", "no pose"});
  write_file(dir / "norm.tum", "0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0.5 0.5\n");
  expect_error([&] { read_tum_poses((dir / "norm.tum").string()); }, {"norm.tum:2", "quaternion"});
  write_file(dir / "nan.tum", "0 0 nan 0 0 0 0 1\n");
  expect_error([&] { read_tum_poses((dir / "nan.tum").string()); }, {"nan.tum:1", "8 finite"});
}

TEST(KittiIo, TimesRoundTripAndErrors) {
  const auto dir = temp_dir("times");
  write_times((dir / "t.txt").string(), {0.0, 0.103, 0.207});
  const auto t = read_times((dir / "t.txt").string());
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[2], 0.207, 1e-9);
  write_file(dir / "bad.txt", "0.0\n0.2\n0.1\n");
  expect_error([&] { read_times((dir / "bad.txt").string()); }, {"bad.txt:3", "decrease"});
  write_file(dir / "bad2.txt", "0.0\nabc\n");
  expect_error([&] { read_times((dir / "bad2.txt").string()); }, {"bad2.txt:2"});
}

TEST(KittiIo, PoseWriterFlushesEveryLine) {
  const auto dir = temp_dir("writer");
  PoseFileWriter w((dir / "out.txt").string());
  w.write(Pose::Identity());
  // Without closing the writer the line is already on disk (an interrupted run keeps its prefix).
  const auto r = read_poses((dir / "out.txt").string());
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].isApprox(Pose::Identity()));
}

// Hand-computed camera <-> LiDAR conversions with KITTI's axis convention.
TEST(Frames, CameraLidarConversionMatchesHandComputation) {
  Pose Tr = Pose::Identity();  // velodyne -> camera: x_cam = -y_velo, y_cam = -z_velo, z_cam = x_velo
  Tr.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  Tr.translation() = Eigen::Vector3d(0.0, -0.08, -0.27);

  // Camera moves 1 m forward (camera z): the LiDAR moves 1 m along its x.
  Pose P = Pose::Identity();
  P.translation() = Eigen::Vector3d(0, 0, 1);
  const Pose T = lidar_pose_from_camera(P, Tr);
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_TRUE(T.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));

  // Camera yaws left by 10 deg (about camera -y, i.e. up): the LiDAR yaws left about +z. The rig rotates
  // about the camera centre, so the LiDAR (0.27 m behind, 0.08 m above in LiDAR terms) swings sideways:
  // t = R_z * c - c with c = camera position in LiDAR frame = (0.27, 0, -0.08)... computed by hand below.
  const double a = 10.0 * M_PI / 180.0;
  P = Pose::Identity();
  P.linear() = Eigen::AngleAxisd(a, -Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Pose Ty = lidar_pose_from_camera(P, Tr);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(Ty.linear().isApprox(Rz, 1e-12));
  const Eigen::Vector3d c_in_velo(0.27, 0.0, -0.08);  // camera centre = Tr^-1 * 0
  EXPECT_TRUE((Tr.inverse() * Eigen::Vector3d::Zero()).isApprox(c_in_velo, 1e-12));
  const Eigen::Vector3d expected_t = c_in_velo - Rz * c_in_velo;
  EXPECT_TRUE(Ty.translation().isApprox(expected_t, 1e-12)) << Ty.translation().transpose();

  // And back.
  EXPECT_TRUE(camera_pose_from_lidar(Ty, Tr).isApprox(P, 1e-12));
  const auto many = camera_poses_from_lidar(lidar_poses_from_camera({P, P.inverse()}, Tr), Tr);
  EXPECT_TRUE(many[1].isApprox(P.inverse(), 1e-12));
}

}  // namespace
}  // namespace sp
