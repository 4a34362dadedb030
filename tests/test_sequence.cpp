// KittiSequence, the frame-skip view, the ring split, the dataset root and the config loader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "common/config.hpp"
#include "common/error.hpp"
#include "data/dataset_root.hpp"
#include "data/frames.hpp"
#include "data/rings.hpp"
#include "data/sequence.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

using test::temp_dir;
using test::write_file;

// A tiny dataset: `n` scans, calib, times, and ground truth moving 1 m forward a frame.
std::filesystem::path make_dataset(const std::string& name, int n) {
  const auto root = temp_dir(name);
  const auto seq = root / "sequences" / "03";
  Calibration c;
  c.Tr.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  write_calib((seq / "calib.txt").string(), c);
  std::vector<double> t;
  std::vector<Pose> gt;
  for (int i = 0; i < n; ++i) {
    write_velodyne_bin((seq / "velodyne" / frame_file_name(std::size_t(i))).string(),
                       PointCloud(std::size_t(10 + i), PointXYZI{float(i), 1, 2, 0.5f}));
    t.push_back(0.1 * i);
    Pose P = Pose::Identity();
    P.translation() = Eigen::Vector3d(0, 0, double(i));  // camera z = forward
    gt.push_back(P);
  }
  write_times((seq / "times.txt").string(), t);
  write_poses((root / "poses" / "03.txt").string(), gt);
  return root;
}

TEST(Sequence, ReadsFramesTimesAndGroundTruth) {
  const auto root = make_dataset("ok", 6);
  KittiSequence s(root.string(), "03");
  EXPECT_EQ(s.size(), 6u);
  EXPECT_EQ(s.cloud(4).size(), 14u);
  EXPECT_EQ(s.cloud(4)[0].x, 4.f);
  EXPECT_NEAR(s.time(5), 0.5, 1e-12);
  ASSERT_TRUE(s.has_ground_truth());
  // Camera forward is LiDAR x.
  EXPECT_TRUE(s.gt_lidar(3).translation().isApprox(Eigen::Vector3d(3, 0, 0), 1e-9));
  EXPECT_THROW(s.cloud(6), Error);
}

TEST(Sequence, MissingFrameIsAnError) {
  const auto root = make_dataset("gap", 5);
  std::filesystem::remove(root / "sequences" / "03" / "velodyne" / "000002.bin");
  try {
    KittiSequence s(root.string(), "03");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("000002.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

TEST(Sequence, FewerPosesThanScansIsAnError) {
  const auto root = make_dataset("poses", 5);
  write_file(root / "poses" / "03.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_THROW(KittiSequence(root.string(), "03"), Error);
}

TEST(Sequence, MissingSequenceIsAnError) {
  const auto root = make_dataset("nosuch", 2);
  EXPECT_THROW(KittiSequence(root.string(), "07"), Error);
}

TEST(FrameSkip, EveryDeltaThFrame) {
  EXPECT_EQ(FrameSkipView(10, 3).frames(), (std::vector<std::size_t>{0, 3, 6, 9}));
  EXPECT_EQ(FrameSkipView(10, 5, 2).frames(), (std::vector<std::size_t>{2, 7}));
  EXPECT_EQ(FrameSkipView(10, 1, 4, 6).frames(), (std::vector<std::size_t>{4, 5, 6}));
  EXPECT_EQ(FrameSkipView(10, 2, 0, 100).frames().back(), 8u);
  EXPECT_THROW(FrameSkipView(10, 0), Error);
  EXPECT_THROW(FrameSkipView(10, 1, 11), Error);
}

// Rings in KITTI order (top first, azimuth increasing from forward), one ring with a sky gap.
TEST(Rings, SplitsRingOrderedScans) {
  PointCloud c;
  std::vector<int> truth;
  for (int r = 0; r < 64; ++r)
    for (int k = 0; k < 500; ++k) {
      const double az = 2 * M_PI * (k + 0.3) / 500.0;
      if (r == 3 && az > 1.0) break;  // ring 3 only sees the front-left
      const double el = (2.0 - 0.4 * r) * M_PI / 180.0;
      const double rng = 10.0;
      c.push_back({float(rng * std::cos(el) * std::cos(az)), float(rng * std::cos(el) * std::sin(az)),
                   float(rng * std::sin(el)), 0.3f});
      truth.push_back(r);
    }
  const RingSplit s = split_rings_by_azimuth(c);
  EXPECT_EQ(s.ring_count, 64);
  EXPECT_EQ(s.ring_of_point, truth);
  EXPECT_EQ(split_rings_by_azimuth({}).ring_count, 0);
}

struct Inner {
  double gain = 1.5;
  template <class V>
  void visit(V& v) { v("gain", gain, {0, 10}); }
};
struct Outer {
  int count = 3;
  bool on = false;
  std::string name = "x";
  std::vector<double> list = {1, 2};
  Inner inner;
  template <class V>
  void visit(V& v) {
    v("count", count, {1, 100});
    v("on", on);
    v("name", name);
    v("list", list);
    v.section("inner", inner);
  }
};

TEST(Config, LoadsValidatesAndRoundTrips) {
  const auto dir = temp_dir("cfg");
  write_file(dir / "a.yaml", "count: 7\ninner:\n  gain: 2.5\nlist: [3, 4, 5]\n");
  Outer o = load_config<Outer>((dir / "a.yaml").string());
  EXPECT_EQ(o.count, 7);
  EXPECT_DOUBLE_EQ(o.inner.gain, 2.5);
  EXPECT_EQ(o.list, (std::vector<double>{3, 4, 5}));
  EXPECT_EQ(o.name, "x");

  write_file(dir / "rt.yaml", config_to_yaml(o));
  Outer back = load_config<Outer>((dir / "rt.yaml").string());
  EXPECT_EQ(back.count, 7);
  EXPECT_DOUBLE_EQ(back.inner.gain, 2.5);
  EXPECT_EQ(back.list, o.list);

  auto message = [&](const std::string& yaml) {
    write_file(dir / "bad.yaml", yaml);
    try {
      load_config<Outer>((dir / "bad.yaml").string());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("cuont: 3\n").find("unknown key 'cuont'"), std::string::npos);
  EXPECT_NE(message("inner:\n  gian: 1\n").find("unknown key 'inner.gian'"), std::string::npos);
  EXPECT_NE(message("count: 0\n").find("'count' = 0 is out of range"), std::string::npos);
  EXPECT_NE(message("inner:\n  gain: -1\n").find("inner.gain"), std::string::npos);
  EXPECT_NE(message("count: many\n").find("invalid value 'many'"), std::string::npos);
  EXPECT_NE(message("count: [1\n").find("invalid YAML"), std::string::npos);
  EXPECT_NE(message("on: maybe\n").find("'on'"), std::string::npos);
  EXPECT_THROW(load_config<Outer>((dir / "none.yaml").string()), Error);
}

// The root comes from the flag, else the config, else $SP_KITTI_ROOT, else the simulated default, which then
// lists the requested sequences it lacks; resolving writes nothing.
TEST(DatasetRoot, FlagThenConfigThenEnvironmentThenTheDefault) {
  const char* saved = std::getenv("SP_KITTI_ROOT");
  const std::string saved_value = saved ? saved : "";
  ::unsetenv("SP_KITTI_ROOT");
  const auto cache = make_dataset("dataset_root", 2);  // holds sequence 03
  DatasetSourceConfig cfg;
  cfg.sim_cache_dir = cache.string();
  DatasetRoot r = resolve_dataset_root("", cfg, {"03", "07"});
  EXPECT_TRUE(r.simulated_default);
  EXPECT_EQ(r.root, cache.string());
  EXPECT_EQ(r.missing, std::vector<std::string>{"07"});
  EXPECT_FALSE(std::filesystem::exists(cache / "sequences" / "07"));

  ::setenv("SP_KITTI_ROOT", "/from/env", 1);
  r = resolve_dataset_root("", cfg, {"07"});
  EXPECT_EQ(r.root, "/from/env");
  EXPECT_FALSE(r.simulated_default);
  EXPECT_TRUE(r.missing.empty());
  cfg.kitti_root = "/from/config";
  EXPECT_EQ(resolve_dataset_root("", cfg, {"07"}).root, "/from/config");
  EXPECT_EQ(resolve_dataset_root("/from/flag", cfg, {"07"}).root, "/from/flag");
  if (saved) ::setenv("SP_KITTI_ROOT", saved_value.c_str(), 1);
  else ::unsetenv("SP_KITTI_ROOT");
}

}  // namespace
}  // namespace sp
