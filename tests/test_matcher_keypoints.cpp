// Key-point selection (paper Eq. 1) and pillars: exact counts on real and simulated scans, fewer usable
// points, the pillar feature layout, and the repeatability the ground truth depends on (printed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "common/error.hpp"
#include "data/frames.hpp"
#include "data/sequence.hpp"
#include "matcher/ground.hpp"
#include "matcher/keypoint_selector.hpp"
#include "matcher/keypoints.hpp"
#include "matcher/pillars.hpp"
#include "matcher/structure_keypoints.hpp"
#include "odometry/feature_extraction.hpp"
#include "simulator/simulator.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

constexpr double kRepeatRadius = 0.1;  // m, the paper's ground-truth match distance

void expect_valid(const Keypoints& kp, const PointCloud& cloud, int expected) {
  ASSERT_EQ(kp.size(), expected);
  std::set<int> unique(kp.index.begin(), kp.index.end());
  EXPECT_EQ(int(unique.size()), expected);
  for (int i = 0; i < kp.size(); ++i) {
    EXPECT_FLOAT_EQ(kp.xyz(0, i), cloud[std::size_t(kp.index[std::size_t(i)])].x);
    EXPECT_GE(kp.smoothness[std::size_t(i)], 0.f);
  }
}

// Frame 1 of a procedural simulated world of `profile`.
PointCloud simulated_scan(const std::string& profile) {
  SimulatorConfig cfg = load_simulator_config("", profile);
  cfg.frames = 2;
  return ScanSimulator::procedural(cfg)->render(1);
}

// A KITTI-ordered toy scan: `rings` rings of `per_ring` points on a cylinder wall, azimuth increasing.
PointCloud toy_scan(int rings, int per_ring) {
  PointCloud c;
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < per_ring; ++k) {
      const double az = 2 * M_PI * (k + 0.5) / per_ring;
      c.push_back({float(10 * std::cos(az)), float(10 * std::sin(az)), float(-0.2 * r), 0.5f});
    }
  return c;
}

TEST(MatcherKeypoints, ExactCountOnSimulatedScan) {
  const PointCloud scan = simulated_scan("urban");
  const KeypointConfig kc;
  const Keypoints kp = select_keypoints(scan, kc);
  expect_valid(kp, scan, kc.count);
  EXPECT_LE(kp.c_min, kp.c_max);
}

TEST(MatcherKeypoints, ExactCountOnRealScan) {
  const std::string root = test::shared_kitti_root();
  if (root.empty()) GTEST_SKIP() << "../shared/kitti absent";
  const PointCloud scan = KittiSequence(root, "00").cloud(0);
  const KeypointConfig kc;
  const Keypoints kp = select_keypoints(scan, kc);
  expect_valid(kp, scan, kc.count);
  std::printf("real scan: %zu points, %d usable, c_min %.4f c_max %.4f\n", scan.size(), kp.usable_points, kp.c_min,
              kp.c_max);
}

TEST(MatcherKeypoints, FewerUsablePointsGivesAllOfThem) {
  const PointCloud scan = toy_scan(3, 60);
  KeypointConfig kc;
  const Keypoints kp = select_keypoints(scan, kc);
  ASSERT_GT(kp.usable_points, 0);
  ASSERT_LT(kp.usable_points, kc.count);
  expect_valid(kp, scan, kp.usable_points);
  EXPECT_EQ(select_keypoints(PointCloud{}, kc).size(), 0);
  // Exactly n again once n is below the usable count, even with suppression far larger than the scan.
  kc.count = kp.usable_points / 2;
  kc.suppression_radius = 50;
  expect_valid(select_keypoints(scan, kc), scan, kc.count);
}

TEST(MatcherKeypoints, SmoothnessFollowsEquationOne) {
  // A straight wall (planar, c ~ 0) with one ring point pushed out by 0.5 m (sharp); azimuth increasing.
  PointCloud scan;
  for (int k = 0; k < 41; ++k) scan.push_back({10.f, 0.1f + float(k) * 0.1f, 0.f, 0.f});
  scan[20].x = 10.5f;
  KeypointConfig kc;
  kc.half_window = 2;
  const std::vector<float> c = smoothness(scan, kc);
  EXPECT_LT(c[5], 1e-5f);
  // |sum (p_k - p_k')| = 4 * 0.5 m, |S| = 4
  EXPECT_NEAR(c[20], 0.5f / scan[20].xyz().norm(), 1e-5f);
  EXPECT_LT(c[0], 0.f);  // no full neighbourhood
}

TEST(MatcherPillars, FeatureLayout) {
  PointCloud scan = {{1.f, 0.f, 0.f, 0.2f}, {1.2f, 0.f, 1.f, 0.4f}, {3.f, 0.f, 0.f, 0.f}};
  Eigen::Matrix3Xf kp(3, 1);
  kp << 1.f, 0.f, 0.f;
  const int z = 4;
  const Eigen::MatrixXf f = pillar_features(scan, kp, z, PillarConfig{});
  ASSERT_EQ(f.rows(), z * kPillarPointFeatures);
  // nearest first: point 0 (distance 0), then point 1 (0.2 m); point 2 is 2 m away in x-y: rejected
  const Eigen::Vector3f centre(1.1f, 0.f, 0.5f);
  EXPECT_FLOAT_EQ(f(0, 0), 1.f);
  EXPECT_FLOAT_EQ(f(3, 0), 0.2f);
  EXPECT_NEAR(f(4, 0), 1.f - centre.x(), 1e-6);
  EXPECT_NEAR(f(6, 0), -centre.z(), 1e-6);
  EXPECT_FLOAT_EQ(f(7, 0), 1.f);
  EXPECT_FLOAT_EQ(f(11 + 2, 0), 1.f);
  EXPECT_NEAR(f(11 + 8, 0), 0.2f, 1e-6);
  EXPECT_FLOAT_EQ(f(11 + 10, 0), 1.f);
  EXPECT_EQ(f.bottomRows(2 * kPillarPointFeatures).cwiseAbs().maxCoeff(), 0.f);  // zero padding
}

// The grid search equals a brute-force search: every point within d in x-y, nearest first (ties by scan
// order), on a simulated scan whose key-points include the densest ground near the car.
TEST(MatcherPillars, GridSearchEqualsBruteForce) {
  const PointCloud scan = simulated_scan("urban");
  const Keypoints kp = select_keypoints(scan, KeypointConfig{});
  const int z = 128;
  const Eigen::MatrixXf f = pillar_features(scan, kp.xyz, z, PillarConfig{}, 1);
  int full = 0;
  for (int i = 0; i < kp.size(); i += 7) {
    std::vector<std::pair<float, int>> all;
    for (std::size_t k = 0; k < scan.size(); ++k) {
      const float dx = kp.xyz(0, i) - scan[k].x, dy = kp.xyz(1, i) - scan[k].y;
      const float d2 = dx * dx + dy * dy;
      if (d2 < 0.25f) all.emplace_back(d2, int(k));
    }
    std::sort(all.begin(), all.end());
    const int count = std::min(int(all.size()), z);
    full += count == z;
    for (int o = 0; o < count; ++o)
      ASSERT_EQ(f(o * kPillarPointFeatures + 1, i), scan[std::size_t(all[std::size_t(o)].second)].y) << i << " " << o;
    if (count < z) {
      EXPECT_EQ(f(count * kPillarPointFeatures + 7, i), 0.f);  // padding after the last point
    }
  }
  EXPECT_GT(full, 0);  // some pillars are full (the nearest 128 of more)
  // Non-finite key-points get empty pillars instead of undefined behaviour.
  Eigen::Matrix3Xf bad(3, 2);
  bad << NAN, 1.f, 0.f, 0.f, 0.f, 0.f;
  const Eigen::MatrixXf g = pillar_features(scan, bad, 4, PillarConfig{});
  EXPECT_EQ(g.col(0).cwiseAbs().maxCoeff(), 0.f);
}

// A ray-cast toy street seen from `sensor` (x, y; 1.7 m above the ground z = 0): a thin pole at `pole`
// (radius 0.05 m, 4 m tall) and a straight wall along y = -8. Points in the sensor frame.
PointCloud toy_street(const Eigen::Vector2d& sensor, const Eigen::Vector2d& pole, double az_step_deg) {
  PointCloud c;
  const double h = 1.7, r = 0.05;
  for (int ring = 0; ring < 64; ++ring) {
    const double el = (-24.8 + ring * 26.8 / 63) * M_PI / 180;
    for (double az = -180; az < 180; az += az_step_deg) {
      const Eigen::Vector3d d(std::cos(el) * std::cos(az * M_PI / 180), std::cos(el) * std::sin(az * M_PI / 180), std::sin(el));
      const Eigen::Vector3d o(sensor.x(), sensor.y(), h);
      double best = 40;
      if (d.z() < 0) best = std::min(best, -h / d.z());  // ground
      if (d.y() < 0) {                                   // wall, 0-60 m along x, 6 m tall
        const double t = (-8 - o.y()) / d.y();
        const Eigen::Vector3d p = o + t * d;
        if (t < best && p.x() > 0 && p.x() < 60 && p.z() < 6) best = t;
      }
      {  // pole: |(o + t d - pole)_xy| = r
        const Eigen::Vector2d q = o.head<2>() - pole, dd = d.head<2>();
        const double a = dd.squaredNorm(), b = 2 * q.dot(dd), cc = q.squaredNorm() - r * r, disc = b * b - 4 * a * cc;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          if (t > 0 && t < best && (o + t * d).z() < 4) best = t;
        }
      }
      if (best >= 40) continue;
      const Eigen::Vector3d p = best * d;  // sensor frame
      c.push_back({float(p.x()), float(p.y()), float(p.z()), 0.5f});
    }
  }
  return c;
}

// The structure selector finds a pole's centre from two viewpoints 8 m apart with different sampling
// (azimuth steps 0.1 and 0.17 deg), at the same height above the ground.
TEST(StructureKeypoints, PoleCentreFromTwoViewpoints) {
  const Eigen::Vector2d pole(14, 4);
  KeypointConfig kc;
  kc.selector = "structure";
  kc.structure.fill_with_smoothness = false;
  std::vector<Eigen::Vector2f> found;
  for (const auto& [sensor, step] : {std::pair{Eigen::Vector2d(0, 0), 0.1}, std::pair{Eigen::Vector2d(8, 0.5), 0.17}}) {
    const PointCloud scan = toy_street(sensor, pole, step);
    const Keypoints kp = select_keypoints(scan, kc);
    ASSERT_GT(kp.size(), 0);
    const Eigen::Vector2f want = (pole - sensor).cast<float>();
    int best = 0;
    for (int i = 0; i < kp.size(); ++i) {
      EXPECT_EQ(kp.index[std::size_t(i)], -1);
      if ((kp.xyz.col(i).head<2>() - want).norm() < (kp.xyz.col(best).head<2>() - want).norm()) best = i;
    }
    const double d = (kp.xyz.col(best).head<2>() - want).norm();
    std::printf("toy street from (%.1f, %.1f): %d structure key-points, pole centre found %.3f m off\n", sensor.x(),
                sensor.y(), kp.size(), d);
    EXPECT_LT(d, 0.05);  // the visible half of a 0.05 m pole has its centroid 2 r / pi = 0.03 m off
    EXPECT_NEAR(kp.xyz(2, best), -1.7 + kc.structure.height, 0.02);  // flat ground: exact
    found.push_back(kp.xyz.col(best).head<2>() + sensor.cast<float>());
  }
  EXPECT_LT((found[0] - found[1]).norm(), 0.06);  // the same spot from both
}

TEST(StructureKeypoints, ExactCountWithTheSmoothnessFillAndBadSelector) {
  const PointCloud scan = simulated_scan("urban");
  KeypointConfig kc;
  kc.selector = "structure";
  const Keypoints kp = select_keypoints(scan, kc);
  ASSERT_EQ(kp.size(), kc.count);
  const int constructed = int(std::count(kp.index.begin(), kp.index.end(), -1));
  std::printf("structure key-points on a simulated scan: %d centres + %d by smoothness\n", constructed, kp.size() - constructed);
  EXPECT_GT(constructed, 50);
  // The filled ones are the paper's picks, at least `suppression` from every centre in x-y.
  for (int i = constructed; i < kp.size(); ++i)
    for (int j = 0; j < constructed; ++j)
      ASSERT_GE((kp.xyz.col(i).head<2>() - kp.xyz.col(j).head<2>()).norm(), kc.structure.suppression - 1e-4);
  kc.selector = "corners";
  try {
    select_keypoints(scan, kc);
    ADD_FAILURE() << "no error for an unknown selector";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("'corners'"), std::string::npos) << e.what();
  }
}

// The fill takes none of the paper's picks on the ground (fill_off_ground): a ring on the ground is a
// circle about the sensor, so such picks sit still in the sensor frame. A simulated highway scan, where
// they are a third of the fill; the structure centres are the same either way.
TEST(StructureKeypoints, TheFillTakesNoPickOnTheGround) {
  const PointCloud scan = simulated_scan("highway");
  KeypointConfig kc;
  kc.selector = "structure";
  const Eigen::Vector3f plane = structure_centres(scan, kc).ground;
  auto on_ground = [&](const Keypoints& kp) {
    int n = 0;
    for (int i = 0; i < kp.size(); ++i)
      n += kp.xyz(2, i) < plane_z(plane, kp.xyz(0, i), kp.xyz(1, i)) + float(kc.structure.ground_clearance);
    return n;
  };
  const Keypoints off = select_keypoints(scan, kc);
  kc.structure.fill_off_ground = false;
  const Keypoints all = select_keypoints(scan, kc);
  const int centres = int(std::count(all.index.begin(), all.index.end(), -1));
  std::printf("highway scan: %d centres; fill on the ground %d of %d, with fill_off_ground %d of %d\n", centres,
              on_ground(all), all.size(), on_ground(off), off.size());
  EXPECT_GT(on_ground(all), 50);  // 111 of its 303 fill picks
  EXPECT_EQ(on_ground(off), 0);
  EXPECT_EQ(off.size(), all.size());  // the paper's selector picks among the off-ground points: still n
  ASSERT_EQ(std::count(off.index.begin(), off.index.end(), -1), centres);
  EXPECT_TRUE(off.xyz.leftCols(centres).isApprox(all.xyz.leftCols(centres), 0.f));
}

// The paper's selector restricted to flagged points (the structure fill off the ground): every pick is
// flagged, the count is still exact, and a flag vector of another size is an error naming both sizes.
TEST(MatcherKeypoints, TheSelectorPicksAmongTheEligiblePointsOnly) {
  const PointCloud scan = simulated_scan("urban");
  const RingSplit rings = split_rings_by_azimuth(scan);
  KeypointConfig kc;
  std::vector<char> ahead(scan.size());
  for (std::size_t k = 0; k < scan.size(); ++k) ahead[k] = scan[k].x > 0;
  const Keypoints all = select_smoothness_keypoints(scan, rings, kc);
  const Keypoints kp = select_smoothness_keypoints(scan, rings, kc, ahead);
  const int all_behind = int((all.xyz.row(0).array() <= 0).count());
  std::printf("urban scan: %d of %d picks behind the sensor; with the flags %d of %d\n", all_behind, all.size(),
              int((kp.xyz.row(0).array() <= 0).count()), kp.size());
  EXPECT_GT(all_behind, 100);
  ASSERT_EQ(kp.size(), kc.count);
  EXPECT_EQ((kp.xyz.row(0).array() <= 0).count(), 0);
  for (int i = 0; i < kp.size(); ++i) EXPECT_TRUE(ahead[std::size_t(kp.index[std::size_t(i)])]);
  EXPECT_LT(kp.usable_points, all.usable_points);
  ahead.pop_back();
  try {
    select_smoothness_keypoints(scan, rings, kc, ahead);
    ADD_FAILURE() << "a flag vector of another size was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(scan.size())), std::string::npos) << e.what();
  }
}

// The pipeline splits a scan into rings once and hands the split to the features and the key-points
// (issue: one scan, one ring split): the same key-points and features as when each splits it itself, and a
// split of another scan is refused with both sizes named.
TEST(MatcherKeypoints, SharedRingSplitGivesTheSameKeypointsAndFeatures) {
  const PointCloud scan = simulated_scan("urban");
  const RingSplit split = split_rings_by_azimuth(scan);
  ASSERT_GT(split.ring_count, 50);
  for (const char* selector : {"smoothness", "structure"}) {
    KeypointConfig kc;
    kc.selector = selector;
    const Keypoints own = select_keypoints(scan, kc), shared = select_keypoints(scan, split, kc);
    EXPECT_EQ(own.index, shared.index) << selector;
    EXPECT_TRUE(own.xyz.isApprox(shared.xyz, 0.f)) << selector;
    EXPECT_EQ(own.smoothness, shared.smoothness) << selector;
  }
  const FeatureConfig fc;
  const Features own = extract_features(scan, fc), shared = extract_features(scan, split, fc);
  ASSERT_GT(own.less_flat.size(), 1000u);
  ASSERT_EQ(own.sharp.size(), shared.sharp.size());
  ASSERT_EQ(own.less_flat.size(), shared.less_flat.size());
  for (std::size_t i = 0; i < own.less_flat.size(); ++i) ASSERT_EQ(own.less_flat[i].xyz(), shared.less_flat[i].xyz());
  PointCloud shorter = scan;
  shorter.resize(scan.size() - 10);
  for (int which = 0; which < 2; ++which) {
    try {
      if (which == 0) select_keypoints(shorter, split, KeypointConfig{});
      else extract_features(shorter, split, fc);
      ADD_FAILURE() << "no error for a ring split of another scan";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(std::to_string(scan.size()) + " points for a scan of " +
                                           std::to_string(shorter.size())), std::string::npos) << e.what();
    }
  }
}

// Repeatability: the fraction of A's key-points with one of B's within 0.1 m under the true motion.
TEST(MatcherKeypoints, RepeatabilitySimulatedAndReal) {
  const KeypointConfig kc;
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.frames = 12;
  auto sim = ScanSimulator::procedural(cfg);
  const Keypoints k0 = select_keypoints(sim->render(1), kc);
  // Measured 0.47 / 0.22 / 0.14 (0.21 / 0.10 / 0.07 with the 0.3 m suppression radius of before).
  const std::map<int, double> floor = {{1, 0.35}, {5, 0.15}, {10, 0.09}};
  for (int delta : {1, 5, 10}) {
    const Keypoints kd = select_keypoints(sim->render(std::size_t(1 + delta)), kc);
    const Pose T = relative_pose(sim->route().T_w_lidar[1], sim->route().T_w_lidar[std::size_t(1 + delta)]);
    const double rep = keypoint_repeatability(k0.xyz, kd.xyz, T, kRepeatRadius);
    std::printf("repeatability simulated delta %2d: %.3f\n", delta, rep);
    EXPECT_GT(rep, floor.at(delta));
  }
  const std::string root = test::shared_kitti_root();
  if (root.empty()) return;
  const KittiSequence seq(root, "00");
  const std::string gt = std::string(SP_SHARED_DIR) + "/kitti/semantic_kitti_poses/00.txt";
  if (!std::filesystem::exists(gt)) return;
  const std::vector<Pose> P = read_poses(gt);
  const Keypoints r0 = select_keypoints(seq.cloud(0), kc);
  for (std::size_t j : {std::size_t(1), std::size_t(2)}) {
    const Pose T = relative_pose(lidar_pose_from_camera(P[0], seq.Tr()), lidar_pose_from_camera(P[j], seq.Tr()));
    const double rep = keypoint_repeatability(r0.xyz, select_keypoints(seq.cloud(j), kc).xyz, T, kRepeatRadius);
    std::printf("repeatability real (00, 0-%zu) delta %zu: %.3f\n", j, j, rep);
    EXPECT_GT(rep, 0.18);  // measured 0.27 / 0.24
  }
}

}  // namespace
}  // namespace sp
