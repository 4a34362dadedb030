// The realism report's registration statistics on synthetic scans whose answer is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Core>

#include "data/surface_stats.hpp"

namespace sp {
namespace {

// A KITTI-ordered sweep over flat ground 1.73 m below the sensor: 64 rings from -3 to -24.9 deg, each ring
// 2016 columns from azimuth 0 upwards, every ring's heights shifted by offset[ring] (its laser's error).
PointCloud flat_ground_sweep(const std::vector<double>& offset, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  PointCloud cloud;
  for (int k = 0; k < 64; ++k) {
    const double el = (-3.0 - 21.9 * k / 63.0) * M_PI / 180.0;
    const double rho = 1.73 / std::tan(-el);
    for (int c = 0; c < 2016; ++c) {
      const double az = 2 * M_PI * (c + 0.5) / 2016.0;
      cloud.push_back({float(rho * std::cos(az)), float(rho * std::sin(az)),
                       float(-1.73 + offset[std::size_t(k)] + noise * n01(rng)), 0.3f});
    }
  }
  return cloud;
}

TEST(SurfaceStats, PerLaserOffsetsOfKnownSizeAreMeasured) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> none(64, 0.0), offsets(64);
  for (auto& o : offsets) o = 0.01 * n01(rng);  // 1 cm a laser
  // The road's own shape (a slope with distance) must not count as per-laser error.
  std::vector<double> slope(64);
  for (int k = 0; k < 64; ++k) slope[std::size_t(k)] = 0.002 * 1.73 / std::tan((3.0 + 21.9 * k / 63.0) * M_PI / 180.0);
  const SurfaceStats clean = compute_surface_stats(flat_ground_sweep(none, 0.005, 1));
  const SurfaceStats laser = compute_surface_stats(flat_ground_sweep(offsets, 0.005, 1));
  const SurfaceStats graded = compute_surface_stats(flat_ground_sweep(slope, 0.005, 1));
  EXPECT_GE(laser.road_rings, 20);
  EXPECT_LT(clean.per_laser_offset_std, 0.001);
  EXPECT_NEAR(laser.per_laser_offset_std, 0.01, 0.004);
  EXPECT_LT(graded.per_laser_offset_std, 0.001);
  EXPECT_GT(graded.ring_offset_std, 0.005);  // the all-offsets spread does hold the grade
  // 5 mm of noise a point: the spread within a ring.
  EXPECT_NEAR(clean.ring_scatter, 0.005, 0.001);
  // Flat ground everywhere: planar neighbourhoods with a residual near the noise, no returns closer than 4 m,
  // no gaps and no depth edges.
  EXPECT_GT(clean.planar_share[0], 0.9);
  EXPECT_NEAR(clean.plane_residual_median[0], 0.005, 0.002);
  EXPECT_EQ(clean.near_share, 0.0);
  EXPECT_NEAR(clean.azimuth_step_deg, 360.0 / 2016.0, 1e-3);
  EXPECT_EQ(clean.single_gaps, 0.0);
  EXPECT_EQ(clean.depth_edges, 0.0);
}

TEST(SurfaceStats, GapsAndMixedPixelsAlongARing) {
  PointCloud cloud = flat_ground_sweep(std::vector<double>(64, 0.0), 0.0, 1);
  // Ring 10: drop one column (a lost return) and put a wall 3 m nearer over 100 columns, with one mixed
  // pixel half-way on its first edge.
  const std::size_t first = 10 * 2016;
  const double el = (-3.0 - 21.9 * 10 / 63.0) * M_PI / 180.0;
  for (std::size_t c = 500; c < 600; ++c) {
    auto& p = cloud[first + c];
    const double f = (c == 500 ? 1.5 : 3.0) / std::hypot(p.x, p.y);  // pull the point 3 m (1.5 m) in
    p.x *= float(1 - f), p.y *= float(1 - f), p.z = float(std::tan(el) * std::hypot(p.x, p.y));
  }
  cloud.erase(cloud.begin() + long(first + 1000));
  const SurfaceStats s = compute_surface_stats(cloud);
  EXPECT_NEAR(s.single_gaps * double(cloud.size()), 1.0, 1e-9);
  EXPECT_NEAR(s.depth_edges * double(cloud.size()), 2.0, 1e-9);  // in at 500 (mixed), out at 600
  EXPECT_NEAR(s.mixed_pixel_share, 0.5, 1e-9);
}

TEST(SurfaceStats, ResidualsByIncidenceSeparateAFacingWallFromTheGround) {
  // A wall across the road 15 m ahead (x = 15, |y| < 3 m) in the rings that reach it before the ground,
  // its returns noisy by 2 cm along the beam: a facing plane whose residual is that noise. The ground is
  // never seen facing.
  const double sigma = 0.02, wall_x = 15.0, half_width = 3.0;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  PointCloud cloud = flat_ground_sweep(std::vector<double>(64, 0.0), 0.005, 1);
  const SurfaceStats ground = compute_surface_stats(cloud);
  for (int k = 0; k < 64; ++k) {
    const double el = (-3.0 - 21.9 * k / 63.0) * M_PI / 180.0;
    if (1.73 / std::tan(-el) < wall_x) continue;  // this ring meets the ground first
    for (int c = 0; c < 2016; ++c) {
      const double az = 2 * M_PI * (c + 0.5) / 2016.0;
      if (std::cos(az) <= 0 || std::abs(wall_x * std::tan(az)) > half_width) continue;
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Eigen::Vector3d x = (wall_x / dir.x() + sigma * n01(rng)) * dir;
      cloud[std::size_t(k * 2016 + c)] = {float(x.x()), float(x.y()), float(x.z()), 0.3f};
    }
  }
  const SurfaceStats wall = compute_surface_stats(cloud);
  EXPECT_EQ(ground.incidence_planes[0], 0.0);
  EXPECT_GT(wall.incidence_planes[0], 100.0);
  EXPECT_NEAR(wall.residual_by_incidence[0], sigma, 0.25 * sigma);
}

}  // namespace
}  // namespace sp
