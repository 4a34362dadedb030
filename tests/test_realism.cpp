// The simulator's realism levels: their presets, the per-laser offsets of a sensor unit (measured back by
// the realism report's statistic), and a reference with errors written beside the exact trajectory.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/config.hpp"
#include "common/error.hpp"
#include "data/kitti_io.hpp"
#include "data/sequence.hpp"
#include "data/surface_stats.hpp"
#include "simulator/lidar.hpp"
#include "simulator/reference_error.hpp"
#include "simulator/simulator.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

using test::temp_dir;

TEST(RealismLevels, PresetsUnderTheFilesExplicitKeys) {
  const SimulatorConfig clean = load_simulator_config("", "urban", "clean");
  EXPECT_EQ(clean.sensor.range_noise_sigma, 0.0);
  EXPECT_EQ(clean.sensor.elevation_bias_deg, 0.0);
  EXPECT_EQ(clean.sensor.dropout_probability, 0.0);
  EXPECT_TRUE(clean.reference.exact());
  const SimulatorConfig basic = load_simulator_config("", "urban", "basic");
  EXPECT_EQ(basic.realism, "basic");
  EXPECT_EQ(config_to_yaml(basic.sensor), config_to_yaml(SensorConfig{}));
  EXPECT_TRUE(basic.reference.exact());
  // `kitti` is the default level, and it is every measured effect at once.
  EXPECT_EQ(load_simulator_config("", "urban").realism, "kitti");
  const SimulatorConfig kitti = load_simulator_config("", "highway", "kitti");
  EXPECT_EQ(kitti.realism, "kitti");
  EXPECT_DOUBLE_EQ(kitti.sensor.laser_height_error, 0.006);
  EXPECT_DOUBLE_EQ(kitti.sensor.mixed_pixel_probability, 0.09);
  EXPECT_DOUBLE_EQ(kitti.sensor.ego_hood_front, 2.25);
  EXPECT_EQ(kitti.sensor.ego_occluders_deg.size(), 12u);
  EXPECT_DOUBLE_EQ(kitti.sensor.range_noise_sigma, SensorConfig{}.range_noise_sigma);
  EXPECT_FALSE(kitti.reference.exact());
  EXPECT_DOUBLE_EQ(kitti.world.median_width, load_simulator_config("", "highway").world.median_width);

  // A file's level and its explicit keys; a level named on the command line replaces the file's, its
  // explicit keys still win.
  const auto dir = temp_dir("realism_cfg");
  const auto yaml = (dir / "sim.yaml").string();
  std::ofstream(yaml) << "realism: kitti\nsensor:\n  laser_height_error: 0.01\n";
  const SimulatorConfig file = load_simulator_config(yaml);
  EXPECT_EQ(file.realism, "kitti");
  EXPECT_DOUBLE_EQ(file.sensor.laser_height_error, 0.01);
  EXPECT_FALSE(file.reference.exact());
  const SimulatorConfig over = load_simulator_config(yaml, "", "clean");
  EXPECT_EQ(over.realism, "clean");
  EXPECT_DOUBLE_EQ(over.sensor.laser_height_error, 0.01);
  EXPECT_EQ(over.sensor.range_noise_sigma, 0.0);
  EXPECT_TRUE(over.reference.exact());
  try {
    load_simulator_config("", "urban", "moon");
    FAIL() << "an unknown level must be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'moon'"), std::string::npos);
  }
}

// One scan of a sensor standing at its mount height above an endless flat road, with `extra` in the scene.
PointCloud road_scan(const SensorConfig& sensor, const MeshSet& extra = {}) {
  SimulatorConfig cfg;
  cfg.sensor = sensor;
  cfg.frames = 1;
  Pose T = Pose::Identity();
  T.translation().z() = sensor.mount_height;
  World world;
  world.static_meshes = extra;
  world.static_meshes.add_quad(Material::asphalt, {-300, -300, 0}, {300, -300, 0}, {300, 300, 0}, {-300, 300, 0}, 0.3f);
  ScanSimulator sim(cfg, route_from_lidar_poses({T}, sensor), std::move(world));
  return sim.render(0);
}

PointCloud flat_road_scan(const SensorConfig& sensor) { return road_scan(sensor); }

TEST(RealismLevels, PerLaserOffsetsAreWhatTheRealismReportMeasures) {
  const SimulatorConfig kitti = load_simulator_config("", "urban", "kitti");
  const SurfaceStats with = compute_surface_stats(flat_road_scan(kitti.sensor));
  const SurfaceStats without = compute_surface_stats(flat_road_scan(load_simulator_config("", "urban", "basic").sensor));
  ASSERT_GE(with.road_rings, 20);
  // 0.6 cm a laser, drawn over ~35 road rings: the estimate scatters by about 1 / sqrt(2 x 35).
  EXPECT_GT(with.per_laser_offset_std, 0.0042);
  EXPECT_LT(with.per_laser_offset_std, 0.0085);
  EXPECT_LT(without.per_laser_offset_std, 0.0015);
  // Another unit draws other offsets.
  SensorConfig other = kitti.sensor;
  other.unit_seed = 2;
  const PointCloud a = flat_road_scan(kitti.sensor), b = flat_road_scan(other);
  ASSERT_EQ(a.size(), b.size());  // the beams are the same, only the reported heights move
  double moved = 0;
  for (std::size_t i = 0; i < a.size(); ++i) moved = std::max(moved, double(std::abs(a[i].z - b[i].z)));
  EXPECT_GT(moved, 0.005);
}

TEST(RealismLevels, OccluderWindowsHideTheirBeamsAndNothingElse) {
  SensorConfig sensor = load_simulator_config("", "urban", "clean").sensor;
  const PointCloud open = flat_road_scan(sensor);
  sensor.ego_occluders_deg = {283, 303, -30, -17, 158, 165, -19.5, -13.5};
  const PointCloud masked = flat_road_scan(sensor);
  auto inside = [](const PointXYZI& p, double az0, double az1, double el0, double el1) {
    double az = std::atan2(double(p.y), double(p.x)) * 180.0 / M_PI;
    if (az < 0) az += 360.0;
    const double el = std::atan2(double(p.z), std::hypot(double(p.x), double(p.y))) * 180.0 / M_PI;
    return az > az0 && az < az1 && el > el0 && el < el1;
  };
  std::size_t open_inside = 0, masked_inside = 0;
  for (const auto& p : open) open_inside += inside(p, 284, 302, -29, -18) || inside(p, 159, 164, -19, -14);
  for (const auto& p : masked) masked_inside += inside(p, 284, 302, -29, -18) || inside(p, 159, 164, -19, -14);
  EXPECT_GT(open_inside, 500u);
  EXPECT_EQ(masked_inside, 0u);
  // The windows cover about 20 x 13 and 7 x 6 degrees of the lower block: that many beams, no more.
  const double lost = double(open.size() - masked.size());
  EXPECT_GT(lost, 0.8 * double(open_inside));
  EXPECT_LT(lost, 1.3 * double(open_inside) + 200);
  sensor.ego_occluders_deg = {283, 303, -30};
  EXPECT_THROW(Hdl64Model{sensor}, Error);
  sensor.ego_occluders_deg = {303, 283, -30, -17};
  EXPECT_THROW(Hdl64Model{sensor}, Error);
}

// The road with a row of posts 8 m ahead and to the sides: many depth edges.
PointCloud posts_scan(const SensorConfig& sensor) {
  MeshSet posts;
  for (int k = -10; k <= 10; ++k) {  // 0.4 m wide posts every 1.5 m along a line 8 m ahead
    const float y = 1.5f * float(k);
    posts.add_quad(Material::concrete, {8, y - 0.2f, 0}, {8, y + 0.2f, 0}, {8, y + 0.2f, 4}, {8, y - 0.2f, 4}, 0.4f);
  }
  return road_scan(sensor, posts);
}

TEST(RealismLevels, MixedPixelsPutEdgePointsBetweenTheSurfaces) {
  SensorConfig sensor = load_simulator_config("", "urban", "clean").sensor;
  const SurfaceStats none = compute_surface_stats(posts_scan(sensor));
  sensor.mixed_pixel_probability = 1.0;
  const SurfaceStats all = compute_surface_stats(posts_scan(sensor));
  ASSERT_GT(none.depth_edges, 0.0);
  EXPECT_LT(none.mixed_pixel_share, 0.05);
  EXPECT_GT(all.mixed_pixel_share, 0.5);
  sensor.mixed_pixel_probability = 0.3;
  const SurfaceStats some = compute_surface_stats(posts_scan(sensor));
  EXPECT_GT(some.mixed_pixel_share, none.mixed_pixel_share + 0.05);
  EXPECT_LT(some.mixed_pixel_share, all.mixed_pixel_share - 0.1);
}

TEST(ReferenceErrors, ExactWithoutErrorsAndOfTheConfiguredSizeWith) {
  std::vector<Pose> truth;
  for (int i = 0; i < 2000; ++i) {  // camera frame: 1 m a frame forward (z), a slow turn
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(0.0005 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.0, 0.0, double(i));
    truth.push_back(T);
  }
  ReferenceErrors none(ReferenceConfig{}, 7);
  for (const Pose& T : truth) EXPECT_TRUE(none.next(T).isApprox(T, 1e-12));

  const ReferenceConfig c = load_simulator_config("", "urban", "kitti").reference;
  ReferenceErrors errors(c, 7);
  std::vector<Pose> ref;
  for (const Pose& T : truth) ref.push_back(errors.next(T));
  EXPECT_TRUE(ref.front().isApprox(Pose::Identity(), 1e-12));  // KITTI: relative to the first frame
  // The step differences' lateral spread: an AR(1) of std s and lag-1 coefficient rho differences to
  // s sqrt(2 (1 - rho)).
  double sum = 0, sum2 = 0, length_ref = 0, length_truth = 0;
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
    const Pose d = (truth[i].inverse() * truth[i + 1]).inverse() * (ref[i].inverse() * ref[i + 1]);
    sum += d.translation().x(), sum2 += d.translation().x() * d.translation().x();
    length_ref += (ref[i + 1].translation() - ref[i].translation()).norm();
    length_truth += (truth[i + 1].translation() - truth[i].translation()).norm();
  }
  const double n = double(truth.size() - 1), mean = sum / n;
  const double expected = c.position_noise * std::sqrt(2.0 * (1.0 - c.noise_correlation));
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), expected, 0.25 * expected);
  // The reference's scale: a draw of std 0.28 %, never the exact length.
  const double scale = length_ref / length_truth;
  EXPECT_NE(scale, 1.0);
  EXPECT_NEAR(scale, 1.0, 4 * c.scale_sigma + 1e-3);
}

// A quiet request for `frames` frames of a `profile` world at realism `level` under `root`.
SequenceRequest request(const std::string& seq, const std::string& profile, const std::string& level, int frames,
                        const std::filesystem::path& root) {
  SequenceRequest req;
  req.sequence = seq;
  req.config = load_simulator_config("", profile, level);
  req.config.frames = frames;
  req.progress = false;
  req.output_root = root.string();
  return req;
}

TEST(ReferenceErrors, TheReferenceGoesToPosesAndTheExactTrajectoryToTruth) {
  const auto root = temp_dir("realism_ref");
  SequenceRequest req = request("03", "residential", "kitti", 30, root);
  req.scans = false;
  simulate_sequence(req);
  const auto truth_file = root / "truth" / "03.txt";
  ASSERT_TRUE(std::filesystem::exists(truth_file));
  EXPECT_FALSE(std::filesystem::exists(root / "sequences" / "03" / "velodyne" / "000000.bin"));
  const std::vector<Pose> reference = read_poses((root / "poses" / "03.txt").string());
  const std::vector<Pose> exact = read_poses(truth_file.string());
  ASSERT_EQ(reference.size(), 30u);
  ASSERT_EQ(exact.size(), 30u);
  const double apart = (reference[29].translation() - exact[29].translation()).norm();
  EXPECT_GT(apart, 0.005);
  EXPECT_LT(apart, 0.5);
  // Written without errors the reference is the truth, and a stale truth/ is gone.
  req.config = request("03", "residential", "basic", 30, root).config;
  simulate_sequence(req);
  EXPECT_FALSE(std::filesystem::exists(truth_file));
}

// --no-scans writes another reference for scans already there and leaves them as they are.
TEST(ReferenceErrors, ANewReferenceKeepsTheScans) {
  const auto root = temp_dir("realism_keep");
  SequenceRequest req = request("06", "urban", "kitti", 3, root);
  simulate_sequence(req);
  const auto scan = root / "sequences" / "06" / "velodyne" / "000002.bin";
  const PointCloud before = read_velodyne_bin(scan.string());
  const std::vector<Pose> first = read_poses((root / "poses" / "06.txt").string());
  req.scans = false;
  req.config.reference.heading_noise_deg *= 2;  // another reference model, the same world
  simulate_sequence(req);
  ASSERT_TRUE(std::filesystem::exists(scan));
  const PointCloud after = read_velodyne_bin(scan.string());
  ASSERT_EQ(before.size(), after.size());
  for (std::size_t i = 0; i < before.size(); i += 997) EXPECT_EQ(before[i].x, after[i].x);
  const std::vector<Pose> second = read_poses((root / "poses" / "06.txt").string());
  EXPECT_FALSE(first[2].isApprox(second[2], 1e-9));
  const KittiSequence exact(root.string(), "06", BinFormat::xyzi, PoseSource::exact);
  EXPECT_TRUE(read_poses((root / "truth" / "06.txt").string())[2].isApprox(exact.gt_camera(2), 1e-12));
}

TEST(ReferenceErrors, TrainingReadsTheExactTrajectoryEvaluationTheReference) {
  const auto root = temp_dir("realism_seq");
  simulate_sequence(request("04", "urban", "kitti", 3, root));
  const KittiSequence reference(root.string(), "04");
  const KittiSequence exact(root.string(), "04", BinFormat::xyzi, PoseSource::exact);
  const std::vector<Pose> truth = read_poses((root / "truth" / "04.txt").string());
  const std::vector<Pose> poses = read_poses((root / "poses" / "04.txt").string());
  EXPECT_TRUE(exact.gt_camera(2).isApprox(truth[2], 1e-9));
  EXPECT_TRUE(reference.gt_camera(2).isApprox(poses[2], 1e-9));
  EXPECT_FALSE(reference.gt_camera(2).isApprox(exact.gt_camera(2), 1e-6));
}

}  // namespace
}  // namespace sp
