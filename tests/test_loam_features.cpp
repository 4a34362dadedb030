// A-LOAM scan registration on synthetic geometry: a plane gives flat points only, a box corner gives sharp
// points; the ring methods, the range filter and the voxel filter.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <optional>
#include <thread>

#include "common/error.hpp"
#include "odometry/feature_extraction.hpp"
#include "odometry/voxel_filter.hpp"

namespace {

using Ray = std::function<std::optional<double>(const Eigen::Vector3d& dir)>;

constexpr int kRings = 64, kColumns = 2000;
constexpr double kMaxRange = 100.0, kSensorHeight = 1.73;

// HDL-64E-like elevations, ring 0 = top: 32 rings 1.98 .. -8.35 deg, 32 rings -8.89 .. -24.89 deg (just
// inside A-LOAM's angle limits of 2 and -24.33 deg where it matters).
double elevation_deg(int ring) {
  return ring < 32 ? 1.98 - ring * (10.33 / 31.0) : -8.89 - (ring - 32) * (16.0 / 31.0);
}

// A scan stored as KITTI does: ring by ring, each in increasing azimuth from the forward direction.
sp::PointCloud scan(const Ray& first_hit) {
  sp::PointCloud cloud;
  for (int r = 0; r < kRings; ++r) {
    const double el = elevation_deg(r) * M_PI / 180.0;
    for (int c = 0; c < kColumns; ++c) {
      const double az = 2.0 * M_PI * (c + 0.5) / kColumns;
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const std::optional<double> range = first_hit(dir);
      if (!range || *range > kMaxRange) continue;
      const Eigen::Vector3d p = *range * dir;
      cloud.push_back({float(p.x()), float(p.y()), float(p.z()), 0.5f});
    }
  }
  return cloud;
}

std::optional<double> hit_ground(const Eigen::Vector3d& d) {
  if (d.z() >= -1e-9) return std::nullopt;
  return -kSensorHeight / d.z();
}

// An axis-aligned box standing on the ground, seen from the origin (slab intersection).
struct Box {
  Eigen::Vector3d lo, hi;
  std::optional<double> hit(const Eigen::Vector3d& d) const {
    double t0 = 0, t1 = 1e9;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        if (0 < lo[a] || 0 > hi[a]) return std::nullopt;
        continue;
      }
      double ta = lo[a] / d[a], tb = hi[a] / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 > t1) return std::nullopt;
    return t0;
  }
};

std::optional<double> nearest(std::optional<double> a, std::optional<double> b) {
  if (!a) return b;
  if (!b) return a;
  return std::min(*a, *b);
}

const Box kBox{{10, 4, -kSensorHeight}, {14, 8, 2.0}};  // its convex corner (10, 4) faces the sensor

}  // namespace

TEST(LoamFeatures, PlaneGivesOnlyFlatPoints) {
  const sp::FeatureConfig cfg;
  const sp::Features f = sp::extract_features(scan(hit_ground), cfg);
  EXPECT_TRUE(f.sharp.empty());
  EXPECT_TRUE(f.less_sharp.empty());
  ASSERT_FALSE(f.flat.empty());
  EXPECT_GT(f.less_flat.size(), f.flat.size());
  for (const auto& p : f.flat) EXPECT_NEAR(p.z, -kSensorHeight, 1e-3);
  // At most flat_per_sector flat points in each sector of each ring.
  EXPECT_LE(f.flat.size(), std::size_t((cfg.max_ring + 1) * cfg.sectors * cfg.flat_per_sector));
}

TEST(LoamFeatures, BoxCornerGivesSharpPoints) {
  const sp::FeatureConfig cfg;
  const sp::Features f = sp::extract_features(
      scan([](const Eigen::Vector3d& d) { return nearest(hit_ground(d), kBox.hit(d)); }), cfg);
  ASSERT_FALSE(f.sharp.empty());
  const double edges[3][2] = {{10, 4}, {10, 8}, {14, 4}};  // the box's vertical edges (10, 4) the convex corner
  int at_corner = 0;
  for (const auto& p : f.sharp) {
    double to_edge = 1e9;
    for (const auto& e : edges) to_edge = std::min(to_edge, std::hypot(p.x - e[0], p.y - e[1]));
    if (std::hypot(p.x - 10.0, p.y - 4.0) < 0.3) ++at_corner;
    // A sharp point is on a box edge, or on the ground: behind a depth jump (A-LOAM has no occlusion
    // test) or along the concave ground-box line.
    const bool on_ground = std::abs(p.z + kSensorHeight) < 0.01;
    EXPECT_TRUE(to_edge < 0.3 || on_ground) << p.x << " " << p.y << " " << p.z;
    // Never inside a face: the front face x = 10 and the side face y = 4, away from their edges.
    const bool inside_face = p.z > -kSensorHeight + 0.3 && ((std::abs(p.x - 10.0) < 0.01 && p.y > 4.5 && p.y < 7.5) ||
                                                            (std::abs(p.y - 4.0) < 0.01 && p.x > 10.5 && p.x < 13.5));
    EXPECT_FALSE(inside_face) << p.x << " " << p.y << " " << p.z;
  }
  // The corner is the sharpest feature of the rings above the horizon (no background behind the box);
  // below it, the depth jump at (10, 8) takes the sector's 2 sharp picks and the corner is less-sharp.
  EXPECT_GE(at_corner, 10);
  int corner_less_sharp = 0;
  for (const auto& p : f.less_sharp) corner_less_sharp += std::hypot(p.x - 10.0, p.y - 4.0) < 0.3;
  EXPECT_GE(corner_less_sharp, 25);
  for (const auto& p : f.flat) EXPECT_GT(std::hypot(p.x - 10.0, p.y - 4.0), 0.1);
}

TEST(LoamFeatures, MinimumRangeAndRingLabels) {
  const sp::FeatureConfig cfg;
  const sp::Features f = sp::extract_features(scan(hit_ground), cfg);
  for (const auto* cloud : {&f.flat, &f.less_flat}) {
    for (const auto& p : *cloud) {
      EXPECT_GE(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z), cfg.minimum_range - 1e-3);
      EXPECT_EQ(p.intensity, std::round(p.intensity));  // the ring index, not the reflectance
      EXPECT_LE(p.intensity, cfg.max_ring);
    }
  }
  EXPECT_LT(f.used_points, f.input_points);
}

TEST(LoamFeatures, VerticalAngleFormulaMatchesTheUpperBlock) {
  sp::FeatureConfig cfg;
  cfg.ring_method = "vertical_angle";
  const sp::PointCloud cloud = scan([](const Eigen::Vector3d& d) { return 20.0; });  // a sphere of 20 m
  const std::vector<int> rings = sp::assign_rings(cloud, cfg);
  ASSERT_EQ(rings.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); i += 97) {
    const int true_ring = int(i / kColumns);
    if (true_ring < 32) {
      EXPECT_EQ(rings[i], true_ring) << i;
    }
  }
  cfg.ring_method = "azimuth";
  const std::vector<int> by_azimuth = sp::assign_rings(cloud, cfg);
  for (std::size_t i = 0; i < cloud.size(); i += 97) EXPECT_EQ(by_azimuth[i], int(i / kColumns));
}

// Frame pipelining shares the rings' selections with a helper thread (WorkShare): the same clouds, point for
// point and in the same order, as one thread's.
TEST(LoamFeatures, RingsSharedWithAHelperGiveTheSameFeatures) {
  const sp::FeatureConfig cfg;
  const sp::PointCloud cloud =
      scan([](const Eigen::Vector3d& d) { return nearest(hit_ground(d), kBox.hit(d)); });
  const sp::RingSplit rings = sp::split_rings_by_azimuth(cloud);
  const sp::Features alone = sp::extract_features(cloud, rings, cfg);
  ASSERT_GT(alone.sharp.size(), 0u);
  ASSERT_GT(alone.less_flat.size(), 100u);
  sp::WorkShare share;
  share.begin();
  sp::Features shared;
  std::thread owner([&] {
    shared = sp::extract_features(cloud, rings, cfg, &share);
    share.end();
  });
  share.help();
  owner.join();
  const auto same = [](const sp::PointCloud& a, const sp::PointCloud& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].xyz() != b[i].xyz() || a[i].intensity != b[i].intensity) return false;
    return true;
  };
  EXPECT_TRUE(same(alone.sharp, shared.sharp));
  EXPECT_TRUE(same(alone.less_sharp, shared.less_sharp));
  EXPECT_TRUE(same(alone.flat, shared.flat));
  EXPECT_TRUE(same(alone.less_flat, shared.less_flat));
  EXPECT_EQ(alone.used_points, shared.used_points);
}

TEST(LoamFeatures, EmptyAndTinyScansAndBadConfig) {
  const sp::FeatureConfig cfg;
  const sp::Features empty = sp::extract_features({}, cfg);
  EXPECT_TRUE(empty.sharp.empty() && empty.flat.empty() && empty.less_flat.empty());
  const sp::Features tiny = sp::extract_features({{10, 0, 0, 1}, {10, 0.1f, 0, 1}, {10, 0.2f, 0, 1}}, cfg);
  EXPECT_TRUE(tiny.sharp.empty() && tiny.flat.empty());
  sp::FeatureConfig bad;
  bad.ring_method = "guess";
  EXPECT_THROW(sp::extract_features({}, bad), sp::Error);
}

TEST(LoamVoxelFilter, CentroidPerVoxel) {
  const sp::PointCloud in = {{0.05f, 0.05f, 0.05f, 1}, {0.15f, 0.15f, 0.15f, 3}, {1.05f, 0.05f, 0.05f, 5},
                             {-0.05f, 0.05f, 0.05f, 7}};
  const sp::PointCloud out = sp::voxel_downsample(in, 0.2);
  ASSERT_EQ(out.size(), 3u);  // the first two share a voxel; x = -0.05 lies in the voxel below zero
  int merged = 0;
  for (const auto& p : out)
    if (std::abs(p.x - 0.1f) < 1e-6) {
      ++merged;
      EXPECT_NEAR(p.intensity, 2.0, 1e-6);
    }
  EXPECT_EQ(merged, 1);
  EXPECT_EQ(sp::voxel_downsample(in, 0.0).size(), in.size());
}
