// The KITTI-format LiDAR simulator: exact ray casting, noise, determinism, ground truth consistency,
// KITTI-like scan statistics, the ego vehicle, pose-file driving, profiles.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "common/config.hpp"
#include "common/error.hpp"
#include "data/elevation_correction.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "data/rings.hpp"
#include "data/scan_stats.hpp"
#include "data/sequence.hpp"
#include "simulator/dataset.hpp"
#include "simulator/simulator.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

using test::temp_dir;

// A world of one mesh set, seen from a sensor standing at the origin of a straight road.
std::unique_ptr<ScanSimulator> static_scene(MeshSet meshes, SimulatorConfig cfg) {
  Pose T = Pose::Identity();
  T.translation().z() = cfg.sensor.mount_height;
  Route route = route_from_lidar_poses({T}, cfg.sensor);
  World world;
  world.static_meshes = std::move(meshes);
  return std::make_unique<ScanSimulator>(cfg, std::move(route), std::move(world));
}

MeshSet ground_plane(float albedo) {
  MeshSet m;
  m.add_quad(Material::asphalt, {-300, -300, 0}, {300, -300, 0}, {300, 300, 0}, {-300, 300, 0}, albedo);
  return m;
}

// KITTI's elevation artefact, as the simulator's sensor reproduces it, is what correct_elevation undoes:
// the corrected scan of a biased sensor is the scan of an unbiased one, point for point.
TEST(SimulatorRayCast, ElevationCorrectionUndoesTheSensorsBias) {
  SimulatorConfig cfg;
  cfg.sensor.range_noise_sigma = 0;
  cfg.sensor.dropout_probability = 0;
  ASSERT_NEAR(cfg.sensor.elevation_bias_deg, 0.205, 1e-12);  // the pipeline's default correction
  auto biased = static_scene(ground_plane(0.5f), cfg);
  cfg.sensor.elevation_bias_deg = 0;
  auto exact = static_scene(ground_plane(0.5f), cfg);
  PointCloud corrected = biased->render(0);
  const PointCloud truth = exact->render(0);
  ASSERT_EQ(corrected.size(), truth.size());
  ASSERT_GT(truth.size(), 1000u);
  double before = 0, after = 0;
  correct_elevation(corrected, 0.205);
  const PointCloud raw = biased->render(0);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    before = std::max(before, double((raw[i].xyz() - truth[i].xyz()).norm()));
    after = std::max(after, double((corrected[i].xyz() - truth[i].xyz()).norm()));
  }
  EXPECT_GT(before, 0.05);  // far ground points sink by range x 0.0036
  EXPECT_LT(after, 2e-4);
  PointCloud vertical{{0, 0, 5, 0}};
  correct_elevation(vertical, 0.205);  // on the z axis: no azimuth, left as it is
  EXPECT_EQ(vertical[0].z, 5.f);
}

TEST(SimulatorRayCast, PlaneRangesAreExactWithoutNoise) {
  SimulatorConfig cfg;
  cfg.sensor.range_noise_sigma = 0;
  cfg.sensor.elevation_bias_deg = 0;
  cfg.sensor.dropout_probability = 0;
  auto sim = static_scene(ground_plane(0.5f), cfg);
  const PointCloud scan = sim->render(0);
  ASSERT_GT(scan.size(), 30000u);
  const RingSplit rings = split_rings_by_azimuth(scan);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    // Every return lies on the plane 1.73 m below the sensor, at the range its laser's elevation gives.
    const auto& p = scan[i];
    ASSERT_NEAR(p.z, -1.73f, 2e-3f) << "point " << i;
    const double r = p.xyzd().norm();
    const double el = std::asin(double(p.z) / r);
    ASSERT_LT(el, 0.0);
  }
  // Only downward lasers see a plane below: the upper block's lasers above the horizon return nothing.
  EXPECT_LT(rings.ring_count, 64);
  EXPECT_GT(rings.ring_count, 50);
}

TEST(SimulatorRayCast, RangeNoiseHasTheConfiguredSpread) {
  SimulatorConfig cfg;  // 2 cm default
  cfg.sensor.elevation_bias_deg = 0;
  auto sim = static_scene(ground_plane(0.5f), cfg);
  const PointCloud scan = sim->render(0);
  // Along-beam error = (measured range - true range); the true range from the beam's direction.
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (const auto& p : scan) {
    const Eigen::Vector3d d = p.xyzd().normalized();
    const double r_true = -1.73 / d.z();
    const double e = p.xyzd().norm() - r_true;
    ASSERT_LT(std::abs(e), 6 * 0.02) << "outlier";
    sum += e, sum2 += e * e, ++n;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.002);
}

TEST(SimulatorRayCast, BoxWallsAtTheirDistance) {
  SimulatorConfig cfg;
  cfg.sensor.range_noise_sigma = 0;
  cfg.sensor.elevation_bias_deg = 0;
  MeshSet m = ground_plane(0.5f);
  // A room: walls at x = +-10 m and y = +-8 m around the sensor.
  m.add_box(Material::wall, {10.2f, 0, 3}, Eigen::Matrix3f::Identity(), {0.2f, 8, 3}, 0.5f);
  m.add_box(Material::wall, {-10.2f, 0, 3}, Eigen::Matrix3f::Identity(), {0.2f, 8, 3}, 0.5f);
  m.add_box(Material::wall, {0, 8.2f, 3}, Eigen::Matrix3f::Identity(), {10, 0.2f, 3}, 0.5f);
  m.add_box(Material::wall, {0, -8.2f, 3}, Eigen::Matrix3f::Identity(), {10, 0.2f, 3}, 0.5f);
  auto sim = static_scene(std::move(m), cfg);
  const PointCloud scan = sim->render(0);
  std::size_t on_walls = 0;
  for (const auto& p : scan) {
    if (p.z < -1.7f) continue;  // ground
    // Above the ground every point is on a wall face: x = +-10 or y = +-8 (sensor frame, ground at -1.73).
    const double dx = std::abs(std::abs(p.x) - 10.0), dy = std::abs(std::abs(p.y) - 8.0);
    ASSERT_LT(std::min(dx, dy), 2e-3) << p.x << " " << p.y << " " << p.z;
    ++on_walls;
  }
  EXPECT_GT(on_walls, 60000u);  // the room closes every upper beam
}

// KITTI's artefact: with the default 0.205 deg bias a flat road bends into a bowl, lower with range.
TEST(SimulatorRayCast, ElevationBiasLowersPointsLikeKittis) {
  SimulatorConfig cfg;
  cfg.sensor.range_noise_sigma = 0;
  ASSERT_NEAR(cfg.sensor.elevation_bias_deg, 0.205, 1e-12);
  auto sim = static_scene(ground_plane(0.5f), cfg);
  const PointCloud scan = sim->render(0);
  std::size_t checked = 0;
  for (const auto& p : scan) {
    const double h = std::hypot(double(p.x), double(p.y)), r = p.xyzd().norm();
    // The true point lies on z = -1.73 at elevation el; the reported one 0.205 deg lower at the same range.
    const double el_reported = std::atan2(double(p.z), h);
    const double el_true = el_reported + 0.205 * M_PI / 180.0;
    ASSERT_NEAR(r * std::sin(el_true), -1.73, 2e-3);
    if (h > 20) {
      EXPECT_LT(p.z, -1.73 - 0.9 * h * std::tan(0.205 * M_PI / 180.0));
      ++checked;
    }
  }
  EXPECT_GT(checked, 100u);
}

TEST(SimulatorRayCast, EgoVehicleNeverAppearsAndLowBeamsAreBlocked) {
  SimulatorConfig cfg;
  cfg.frames = 5;
  auto sim = ScanSimulator::procedural(cfg);
  const PointCloud scan = sim->render(4);
  for (const auto& p : scan) {
    const bool inside_car = p.x > -2.6f && p.x < 2.5f && std::abs(p.y) < 0.9f && p.z > -1.6f && p.z < -0.5f;
    ASSERT_FALSE(inside_car) << p.x << " " << p.y << " " << p.z;
  }
  // KITTI's lowest rings lose their forward and rear sectors to the car (about 40 % of the ring).
  const RingSplit rings = split_rings_by_azimuth(scan);
  std::vector<int> count(std::size_t(rings.ring_count), 0);
  for (int r : rings.ring_of_point) ++count[std::size_t(r)];
  ASSERT_EQ(rings.ring_count, 64);
  EXPECT_LT(count[63], 0.75 * 2016);
  EXPECT_GT(count[63], 0.4 * 2016);
  EXPECT_GT(count[40], 0.9 * 2016);
}

// A quiet request for a short sequence of `profile` under `root`.
SequenceRequest short_request(const std::string& seq, const std::string& profile, int frames,
                              const std::filesystem::path& root) {
  SequenceRequest req;
  req.sequence = seq;
  req.config = load_simulator_config("", profile);
  req.config.frames = frames;
  req.progress = false;
  req.output_root = root.string();
  return req;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

bool same_sequence(const std::filesystem::path& a, const std::filesystem::path& b, const std::string& id, int frames) {
  for (int i = 0; i < frames; ++i) {
    const auto f = std::filesystem::path("sequences") / id / "velodyne" / frame_file_name(std::size_t(i));
    if (slurp(a / f) != slurp(b / f)) return false;
  }
  return slurp(a / "poses" / (id + ".txt")) == slurp(b / "poses" / (id + ".txt"));
}

TEST(Simulator, SameSeedAndConfigGiveTheSameBytes) {
  const auto a = temp_dir("a"), b = temp_dir("b"), c = temp_dir("c"), d = temp_dir("d");
  SequenceRequest req = short_request("05", "urban", 4, a);
  simulate_sequence(req);
  req.output_root = b.string();
  simulate_sequence(req);
  EXPECT_TRUE(same_sequence(a, b, "05", 4));
  req.config.threads = 1;  // thread count must not change the result
  req.output_root = d.string();
  simulate_sequence(req);
  EXPECT_TRUE(same_sequence(a, d, "05", 4));
  req.config.seed = 2;
  req.output_root = c.string();
  simulate_sequence(req);
  EXPECT_FALSE(same_sequence(a, c, "05", 4));
}

TEST(Simulator, WritesTheKittiLayout) {
  const auto root = temp_dir("layout");
  const SequenceRequest req = short_request("07", "residential", 3, root);
  const SequenceResult r = simulate_sequence(req);
  EXPECT_EQ(r.frames, 3u);
  KittiSequence s(root.string(), "07");
  EXPECT_EQ(s.size(), 3u);
  ASSERT_TRUE(s.has_ground_truth());
  ASSERT_TRUE(s.has_calib());
  EXPECT_TRUE(s.gt_camera(0).isApprox(Pose::Identity(), 1e-9));
  EXPECT_NEAR(s.time(2), 0.2, 1e-6);
  EXPECT_TRUE(std::filesystem::exists(root / "sequences" / "07" / "simulator.yaml"));
  // The written config reloads to the same profile values.
  const SimulatorConfig back = load_simulator_config((root / "sequences" / "07" / "simulator.yaml").string());
  EXPECT_EQ(back.profile, "residential");
  EXPECT_DOUBLE_EQ(back.world.building_setback_max, req.config.world.building_setback_max);
}

// Ground truth and scans agree: scan j mapped into scan i with the ground-truth motion lands on the same
// surfaces, and a 0.3 m error in that motion is clearly visible.
TEST(Simulator, GroundTruthAlignsConsecutiveScans) {
  for (const std::string profile : {"urban", "residential"}) {
    SimulatorConfig cfg = load_simulator_config("", profile);
    cfg.frames = 12;
    auto sim = ScanSimulator::procedural(cfg);
    const PointCloud a = sim->render(8), b = sim->render(11);
    auto above_ground = [](const PointCloud& c) {
      PointCloud out;
      for (const auto& p : c)
        if (p.z > -1.2f) out.push_back(p);
      return out;
    };
    const PointCloud a_up = above_ground(a), b_up = above_ground(b);
    const Pose T_ab = relative_pose(sim->route().T_w_lidar[8], sim->route().T_w_lidar[11]);
    EXPECT_GT(T_ab.translation().norm(), 1.0) << profile;  // the car moves
    const double good = test::median_nn_distance(a_up, b_up, T_ab, 10);
    Pose off = T_ab;
    off.translation() += T_ab.linear() * Eigen::Vector3d(0, 0.3, 0);
    const double bad = test::median_nn_distance(a_up, b_up, off, 10);
    EXPECT_LT(good, 0.05) << profile;
    EXPECT_GT(bad, good + 0.08) << profile;
  }
}

// KITTI-like statistics (the real scans of ../shared/kitti: ~124k points, 64 rings, ~57 % ground).
TEST(Simulator, ScanStatisticsAreKittiLike) {
  for (const std::string profile : {"urban", "residential", "highway", "country"}) {
    SimulatorConfig cfg = load_simulator_config("", profile);
    cfg.frames = 30;
    auto sim = ScanSimulator::procedural(cfg);
    const ScanStats s = compute_scan_stats(sim->render(29));
    const bool open = profile == "highway" || profile == "country";
    EXPECT_GT(s.points, open ? 85000u : 100000u) << profile;
    EXPECT_LT(s.points, 135000u) << profile;
    EXPECT_GE(s.rings, open ? 58 : 64) << profile;
    EXPECT_LE(s.rings, 64) << profile;
    EXPECT_GT(s.ring_points_median, open ? 1500 : 1800) << profile;  // open land loses upper beams to the sky
    EXPECT_LT(s.ring_points_median, 2100) << profile;
    EXPECT_GT(s.ground_fraction, 0.4) << profile;
    EXPECT_LT(s.ground_fraction, open ? 0.9 : 0.75) << profile;
    EXPECT_GT(s.reflectance_mean, 0.2) << profile;
    EXPECT_LT(s.reflectance_mean, 0.45) << profile;
    EXPECT_LE(s.range_max, 120.0) << profile;
    EXPECT_GT(s.range_hist[0], 0.4) << profile;  // 0-10 m: the lower block on the road
    EXPECT_LT(s.range_hist[0], 0.7) << profile;
    EXPECT_GT(s.range_hist[1] + s.range_hist[2], 0.15) << profile;
    double far = 0;
    for (std::size_t b = 3; b < s.range_hist.size(); ++b) far += s.range_hist[b];
    EXPECT_GT(far, 0.01) << profile;  // structure beyond 30 m
    EXPECT_LT(far, 0.25) << profile;
  }
}

TEST(Simulator, LowestRingSitsAtTheMountHeight) {
  SimulatorConfig cfg = load_simulator_config("", "highway");
  cfg.frames = 3;
  auto sim = ScanSimulator::procedural(cfg);
  const PointCloud scan = sim->render(2);
  const RingSplit rings = split_rings_by_azimuth(scan);
  std::vector<double> z;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (rings.ring_of_point[i] == rings.ring_count - 1) z.push_back(scan[i].z);
  ASSERT_GT(z.size(), 500u);
  std::nth_element(z.begin(), z.begin() + long(z.size() / 2), z.end());
  EXPECT_NEAR(z[z.size() / 2], -1.73, 0.08);
}

TEST(Simulator, DrivesAlongAKittiPoseFile) {
  // A camera-frame trajectory: 10 m/s along camera z with a gentle left turn.
  const auto dir = temp_dir("poses");
  std::vector<Pose> cam;
  for (int i = 0; i < 15; ++i) {
    Pose P = Pose::Identity();
    const double yaw = 0.01 * i;
    P.linear() = Eigen::AngleAxisd(yaw, -Eigen::Vector3d::UnitY()).toRotationMatrix();
    P.translation() = Eigen::Vector3d(-std::sin(yaw) * i, 0.0, std::cos(yaw) * i);
    cam.push_back(P);
  }
  write_poses((dir / "in.txt").string(), cam);
  SequenceRequest req = short_request("09", "country", 1000, dir / "out");
  req.poses_file = (dir / "in.txt").string();
  const auto r = simulate_sequence(req);
  EXPECT_EQ(r.frames, 15u);
  // The default level's poses/ is a reference with KITTI's errors; the trajectory driven is truth/.
  const auto out = read_poses((dir / "out" / "truth" / "09.txt").string());
  ASSERT_EQ(out.size(), cam.size());
  for (std::size_t i = 0; i < cam.size(); ++i) EXPECT_TRUE(out[i].isApprox(cam[i], 1e-6)) << i;
}

// KITTI 08's reference rises 16.3 m over its first 100 frames at 0.1 deg of pitch: a lift no car makes,
// which the road laid under it turned into a tower. A step's climb in the vehicle frame is held to
// route.pose_max_climb_deg; a pitched car's climb is its own and stays.
TEST(SimulatorRoute, AStepThatClimbsAboveTheCarsPitchIsAHeightGlitch) {
  std::vector<Pose> T;  // LiDAR frame: x forward, z up
  Pose P = Pose::Identity();
  for (int i = 0; i < 10; ++i) {  // level car, 0.1 m forward and 0.3 m up a frame
    T.push_back(P);
    P.translation() += Eigen::Vector3d(0.1, 0, 0.3);
  }
  P.linear() = Eigen::AngleAxisd(-5 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();  // nose up
  for (int i = 0; i < 10; ++i) {  // pitched 5 deg, 1 m a frame along its own x
    T.push_back(P);
    P.translation() += P.linear() * Eigen::Vector3d(1, 0, 0);
  }
  ClimbLimit held;
  const auto out = limit_climb(T, 10, &held);
  ASSERT_EQ(out.size(), T.size());
  EXPECT_EQ(held.steps, 10);  // the ten lift steps (the last one onto the ramp); the ramp's steps stay
  EXPECT_NEAR(held.removed_m, 10 * (0.3 - 0.1 * std::tan(10 * M_PI / 180)), 1e-9);
  EXPECT_NEAR(out[9].translation().z(), 9 * 0.1 * std::tan(10 * M_PI / 180), 1e-9);
  EXPECT_NEAR(out[9].translation().x(), T[9].translation().x(), 1e-12);
  for (std::size_t i = 11; i < T.size(); ++i) {
    EXPECT_TRUE(out[i].linear().isApprox(T[i].linear(), 1e-12));
    const Eigen::Vector3d step_in = T[i].translation() - T[10].translation();
    const Eigen::Vector3d step_out = out[i].translation() - out[10].translation();
    EXPECT_LT((step_in - step_out).norm(), 1e-9) << i;  // sin(5 deg) of climb a metre: kept
  }
  ClimbLimit none;
  const auto kept = limit_climb(T, 90, &none);
  EXPECT_EQ(none.steps, 0);
  for (std::size_t i = 0; i < T.size(); ++i) EXPECT_TRUE(kept[i].isApprox(T[i], 1e-12));

  // The ground truth written is the held trajectory, so the scans and the poses agree.
  const auto dir = temp_dir("lift");
  const Calibration calib = simulator_calibration();
  std::vector<Pose> cam;
  for (std::size_t i = 0; i < 12; ++i) cam.push_back(camera_pose_from_lidar(T[0].inverse() * T[i], calib.Tr));
  write_poses((dir / "in.txt").string(), cam);
  SequenceRequest req = short_request("09", "country", 1000, dir / "out");
  req.poses_file = (dir / "in.txt").string();
  simulate_sequence(req);
  const auto gt = read_poses((dir / "out" / "truth" / "09.txt").string());  // the exact trajectory
  ASSERT_EQ(gt.size(), 12u);
  const Eigen::Vector3d lift_in = lidar_poses_from_camera(cam, calib.Tr)[9].translation();
  const Eigen::Vector3d lift_out = lidar_poses_from_camera(gt, calib.Tr)[9].translation();
  EXPECT_NEAR(lift_in.z(), 2.7, 1e-6);
  const double bound = SimulatorConfig{}.route.pose_max_climb_deg;  // the default, 5 deg
  EXPECT_NEAR(lift_out.z(), limit_climb(T, bound)[9].translation().z(), 1e-6);
  EXPECT_NEAR(lift_out.z(), 9 * 0.1 * std::tan(bound * M_PI / 180), 1e-6);
}

TEST(Simulator, MotionDistortionMovesTheSweep) {
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.frames = 20;
  auto plain = ScanSimulator::procedural(cfg);
  cfg.sensor.motion_distortion = true;
  auto skewed = ScanSimulator::procedural(cfg);
  const PointCloud a = plain->render(19), b = skewed->render(19);
  EXPECT_NEAR(double(a.size()), double(b.size()), 0.02 * a.size());
  // Same rays, but later columns were fired from a sensor further along: the clouds differ by up to the
  // distance driven in one sweep.
  EXPECT_GT(test::median_nn_distance(a, b, Pose::Identity(), 10), 0.005);
}

TEST(Simulator, RejectsBadRequests) {
  EXPECT_THROW(load_simulator_config("", "moon"), Error);
  SequenceRequest req;
  req.config = load_simulator_config("", "urban");
  req.output_root = temp_dir("bad").string();
  req.poses_file = (temp_dir("bad") / "missing.txt").string();
  EXPECT_THROW(simulate_sequence(req), Error);
}


double yaw_of(const Pose& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

TEST(SimulatorRoute, GridRoutesTurnStopAndRespectSpeeds) {
  SimulatorConfig cfg = load_simulator_config("", "urban");
  cfg.route.stop_probability = 0.6;
  cfg.route.turn_probability = 0.6;
  const Route r = make_procedural_route(cfg.route, cfg.world, cfg.sensor, 900, 3);
  ASSERT_EQ(r.T_w_lidar.size(), 900u);
  double max_speed = 0, total_yaw = 0;
  int standing = 0;
  for (std::size_t i = 1; i < r.T_w_lidar.size(); ++i) {
    const double v = (r.T_w_lidar[i].translation() - r.T_w_lidar[i - 1].translation()).norm() / 0.1;
    max_speed = std::max(max_speed, v);
    if (v < 0.05) ++standing;
    total_yaw += std::abs(std::remainder(yaw_of(r.T_w_lidar[i]) - yaw_of(r.T_w_lidar[i - 1]), 2 * M_PI));
  }
  EXPECT_LE(max_speed, cfg.route.cruise_speed * (1 + cfg.route.speed_variation) + 0.1);
  EXPECT_GT(max_speed, 0.8 * cfg.route.cruise_speed);
  EXPECT_GE(standing, 10);                // at least one stop of a second or more
  EXPECT_GT(total_yaw, M_PI_2 * 0.9);     // at least one corner
  EXPECT_EQ(r.times.size(), 900u);
  EXPECT_NEAR(r.times[10] - r.times[9], 0.1, 1e-12);
}

TEST(SimulatorRoute, HighwayIsFastAndSmooth) {
  SimulatorConfig cfg = load_simulator_config("", "highway");
  const Route r = make_procedural_route(cfg.route, cfg.world, cfg.sensor, 400, 5);
  auto speed = [&](std::size_t i) { return (r.T_w_lidar[i].translation() - r.T_w_lidar[i - 1].translation()).norm() / 0.1; };
  // Starts below cruise speed (KITTI's drives do not start at full speed), then accelerates.
  EXPECT_LE(speed(1), cfg.route.start_speed_max * cfg.route.cruise_speed + 0.5);
  double vmin = 1e9, vmax = 0, max_pitch = 0;
  for (std::size_t i = 1; i < r.T_w_lidar.size(); ++i) {
    if (i > 250) vmin = std::min(vmin, speed(i));
    vmax = std::max(vmax, speed(i));
    max_pitch = std::max(max_pitch, std::abs(std::asin(r.T_w_lidar[i].linear()(2, 0))));
  }
  EXPECT_GT(vmax, 20.0);
  EXPECT_LE(vmax, 25.0);
  EXPECT_GT(vmin, 12.0);
  EXPECT_LT(max_pitch, std::atan(cfg.world.max_slope) + 0.005);
}

// The profiles are data read over the urban defaults: each sets its own keys, and the effective config of
// every profile (what sp_simulate --print-config prints) loads back unchanged, its values within range.
TEST(SimulatorProfiles, EachProfileSetsItsKeysAndItsConfigLoadsBack) {
  const SimulatorConfig urban = load_simulator_config("", "urban");
  EXPECT_EQ(config_to_yaml(urban.world), config_to_yaml(WorldConfig{}));
  const SimulatorConfig highway = load_simulator_config("", "highway");
  EXPECT_EQ(highway.world.lanes_same, 3);
  EXPECT_TRUE(highway.world.guard_rails);
  EXPECT_FALSE(highway.route.grid);
  EXPECT_DOUBLE_EQ(highway.route.cruise_speed, 23.0);
  EXPECT_DOUBLE_EQ(load_simulator_config("", "residential").world.parking_width, 2.2);
  EXPECT_DOUBLE_EQ(load_simulator_config("", "country").route.speed_variation, 0.15);
  const auto dir = temp_dir("profiles");
  for (const std::string profile : {"urban", "residential", "highway", "country"}) {
    const SimulatorConfig cfg = load_simulator_config("", profile);
    const std::string file = (dir / (profile + ".yaml")).string();
    write_text_file(file, config_to_yaml(cfg));
    EXPECT_EQ(config_to_yaml(load_simulator_config(file)), config_to_yaml(cfg)) << profile;
  }
  EXPECT_THROW(load_simulator_config("", "moon"), Error);
}

TEST(SimulatorWorld, TrafficMovesAlongTheRoad) {
  SimulatorConfig cfg = load_simulator_config("", "highway");
  cfg.frames = 100;
  auto sim = ScanSimulator::procedural(cfg);
  const World& w = sim->world();
  ASSERT_GT(w.actors.size(), 3u);
  int oncoming = 0, same = 0;
  for (const Actor& a : w.actors) {
    const auto p0 = actor_pose(a, sim->route().path, 2.0, sim->route().s_of_frame[20]);
    const auto p1 = actor_pose(a, sim->route().path, 3.0, sim->route().s_of_frame[30]);
    if (!p0 || !p1) continue;
    const double moved = (p1->translation() - p0->translation()).norm();
    EXPECT_GT(moved, 5.0);   // vehicles drive (a speed of at least 5 m/s here)
    EXPECT_LT(moved, 40.0);
    // Driving direction: oncoming vehicles face against the ego's heading.
    const Eigen::Vector3d fwd = p0->linear().col(0);
    const Eigen::Vector3d ego_fwd = sim->route().path.at(sim->route().s_of_frame[20]).tangent;
    (a.oncoming ? oncoming : same) += 1;
    if (a.oncoming) {
      EXPECT_LT(fwd.dot(ego_fwd), 0.0);
    }
    // Nobody drives through the ego car.
    const Eigen::Vector3d ego = sim->route().T_w_lidar[20].translation();
    EXPECT_GT((p0->translation() - ego).head<2>().norm(), 3.0);
  }
  EXPECT_GT(oncoming, 0);
  EXPECT_GT(same, 0);
}

TEST(SimulatorDataset, WritesTheRequestedSequences) {
  DatasetRequest req;
  req.output_root = temp_dir("ds").string();
  req.frames = 2;
  req.only = {"04", "10"};
  req.progress = false;
  EXPECT_EQ(simulate_dataset(req), 2);
  EXPECT_EQ(KittiSequence(req.output_root, "04").size(), 2u);
  EXPECT_EQ(KittiSequence(req.output_root, "10").size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(req.output_root) / "sequences" / "05"));
  const SimulatorConfig c10 = load_simulator_config(req.output_root + "/sequences/10/simulator.yaml");
  EXPECT_EQ(c10.profile, "country");  // 10 is a test sequence of the country profile
  req.only = {"11"};
  EXPECT_THROW(simulate_dataset(req), Error);
  int train = 0;
  for (const auto& s : kitti_like_sequences()) train += s.train;
  EXPECT_EQ(train, 7);  // 00-06 train, 07-10 test
}

}  // namespace
}  // namespace sp
