// The ground of a scan (matcher/ground.hpp): the plane under the sensor, cell heights, and the pose's ground
// step (roll, pitch and z from the two scans' ground heights).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "matcher/ground.hpp"

using namespace sp;

namespace {

constexpr double kDeg = M_PI / 180;

// `count` world points point(x, rng) at random x within 40 m of the sensor at T_w_s, seen from it: those
// within 40 m in the sensor frame.
template <class Point>
void sample_world(PointCloud& c, const Pose& T_w_s, std::mt19937& rng, int count, Point point) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Pose T_s_w = T_w_s.inverse();
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d p = T_s_w * point(T_w_s.translation().x() + 40 * u(rng), rng);
    if (p.head<2>().norm() < 40) c.push_back({float(p.x()), float(p.y()), float(p.z()), 0.f});
  }
}

// A crowned road (3 % down to both sides of y = 0) rising 1 % along x, with a wall along y = 9 (0-4 m high),
// sampled at random (a different sampling for every scan).
double road_z(double x, double y) { return -0.03 * std::abs(y) + 0.01 * x; }

PointCloud crowned_street(const Pose& T_w_s, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  PointCloud c;
  sample_world(c, T_w_s, rng, 60000, [&u](double x, std::mt19937& r) {
    const double y = 8.9 * u(r);
    return Eigen::Vector3d(x, y, road_z(x, y));
  });
  sample_world(c, T_w_s, rng, 20000, [&u](double x, std::mt19937& r) {
    return Eigen::Vector3d(x, 9, road_z(x, 9) + 2 + 2 * u(r));
  });
  return c;
}

// A road on an embankment: level across |y| < 6 (rising 1 % along x), down a 2.5 m bank to the terrain at
// |y| > 9; random points over 80 m x 80 m about the sensor.
double embankment_z(double x, double y) {
  const double bank = std::clamp((std::abs(y) - 6) / 3, 0.0, 1.0);
  return 0.01 * x - 2.5 * bank;
}

PointCloud embankment(const Pose& T_w_s, unsigned seed) {
  std::mt19937 rng(seed);
  PointCloud c;
  std::uniform_real_distribution<double> u(-1, 1);
  sample_world(c, T_w_s, rng, 120000, [&u](double x, std::mt19937& r) {
    const double y = 40 * u(r);
    return Eigen::Vector3d(x, y, embankment_z(x, y));
  });
  return c;
}

Pose sensor_pose(double x, double y, double yaw_deg, double roll_deg, double pitch_deg) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitX()))
                  .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, road_z(x, y) + 1.73);
  return T;
}

// The cells with a height, as world points (centre, height) through the sensor's pose.
std::vector<Eigen::Vector3d> world_cells(const GroundHeights& h, const Pose& T_w_s) {
  std::vector<Eigen::Vector3d> out;
  for (int j = 0; j < h.grid.n; ++j)
    for (int i = 0; i < h.grid.n; ++i) {
      const float z = h.z[std::size_t(j * h.grid.n + i)];
      if (std::isfinite(z)) out.push_back(T_w_s * Eigen::Vector3d(h.grid.centre(i), h.grid.centre(j), z));
    }
  return out;
}

double angle_deg(const Pose& A, const Pose& B) {
  return Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle() / kDeg;
}

// Two viewpoints' ground fits compared at world spots on the true ground: a surface of each fit (f(fit, x,
// y), in its sensor frame) taken to world z under the spot. Worst difference between the two viewpoints,
// and worst distance of either from the true ground.
struct TwoViews {
  double apart = 0, from_truth = 0;
};
// The two viewpoints' scans (scan_of(T_w_s, seed), seeds `seed` and seed + 1) fitted as the structure
// key-points' ground is (2 m cells, 0.25 m inlier, 3-40 m).
template <class Scan>
std::array<GroundFit, 2> fit_views(const std::array<Pose, 2>& T_w_s, Scan scan_of, unsigned seed, const GroundModel& model) {
  return {fit_ground(scan_of(T_w_s[0], seed), Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, model),
          fit_ground(scan_of(T_w_s[1], seed + 1), Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, model)};
}
// World spots (x, y) on the true ground z(x, y).
template <class Z>
std::vector<Eigen::Vector3d> spots_on(std::initializer_list<std::pair<double, double>> xy, Z z) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& [x, y] : xy) out.emplace_back(x, y, z(x, y));
  return out;
}
template <class Surface>
TwoViews compare_views(const std::array<GroundFit, 2>& fits, const std::array<Pose, 2>& T_w_s,
                       const std::vector<Eigen::Vector3d>& spots, Surface surface) {
  TwoViews out;
  for (const Eigen::Vector3d& spot : spots) {
    double z[2];
    for (int s = 0; s < 2; ++s) {
      const Eigen::Vector3d q = T_w_s[s].inverse() * spot;
      z[s] = (T_w_s[s] * Eigen::Vector3d(q.x(), q.y(), surface(fits[s], float(q.x()), float(q.y())))).z();
      out.from_truth = std::max(out.from_truth, std::abs(z[s] - spot.z()));
    }
    out.apart = std::max(out.apart, std::abs(z[0] - z[1]));
  }
  return out;
}
float quadratic_of(const GroundFit& f, float x, float y) { return f.quadratic.z(x, y); }
float plane_of(const GroundFit& f, float x, float y) { return plane_z(f.plane, x, y); }
float surface_of(const GroundFit& f, float x, float y) { return f.z(x, y); }

}  // namespace

// Cell heights are the road's, not the wall's: within the tilt of a cell's width of the surface.
TEST(GroundHeights, AreTheRoadUnderTheWall) {
  const Pose T_w_s = sensor_pose(0, 1, 0, 0, 0);
  const PointCloud scan = crowned_street(T_w_s, 1);
  GroundAlignConfig cfg;
  const GroundHeights h = ground_heights(scan, cfg);
  ASSERT_FALSE(h.empty());
  int cells = 0;
  double worst = 0;
  for (const Eigen::Vector3d& w : world_cells(h, T_w_s)) {
    if (std::abs(w.y()) > 8.4) continue;  // cells cut by the road's edge
    worst = std::max(worst, std::abs(w.z() - road_z(w.x(), w.y())));
    ++cells;
  }
  EXPECT_GT(cells, 900);  // 80 m x 17 m of road in 1 m cells
  EXPECT_LT(worst, 0.03);
}

// The key-point estimators leave roll, pitch and z off by the scans' plane fits (here 0.5 / 0.4 deg and 8 cm);
// the ground step sets them from the crowned road, leaving x, y and yaw.
TEST(AlignGround, RecoversRollPitchAndZ) {
  const Pose T_w_a = sensor_pose(0, 1, 0, 0.3, -0.2), T_w_b = sensor_pose(9, -0.5, 6, -0.4, 0.5);
  const GroundAlignConfig cfg;
  const GroundHeights ha = ground_heights(crowned_street(T_w_a, 1), cfg);
  const GroundHeights hb = ground_heights(crowned_street(T_w_b, 2), cfg);
  const Pose T_true = T_w_a.inverse() * T_w_b;
  Pose T_in = T_true;
  T_in.linear() = (Eigen::AngleAxisd(0.5 * kDeg, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(-0.4 * kDeg, Eigen::Vector3d::UnitY())).toRotationMatrix() * T_true.linear();
  T_in.translation().z() += 0.08;
  const GroundAlignment g = align_ground(ha, hb, T_in, cfg);
  std::printf("ground step: %d cells, correction %.3f deg / %.3f m; error %.4f deg, %.4f m (input %.3f deg)\n",
              g.cells, g.correction_deg, g.correction_z, angle_deg(g.T_a_b, T_true),
              (g.T_a_b.translation() - T_true.translation()).norm(), angle_deg(T_in, T_true));
  ASSERT_TRUE(g.applied);
  EXPECT_GT(g.cells, 500);
  EXPECT_LT(angle_deg(g.T_a_b, T_true), 0.03);
  EXPECT_LT(std::abs(g.T_a_b.translation().z() - T_true.translation().z()), 0.01);
  EXPECT_LT((g.T_a_b.translation() - T_true.translation()).head<2>().norm(), 0.02);  // x, y stay
  // Yaw stays the input's: the step turns about horizontal axes only.
  const Eigen::Vector3d fwd_in = T_in.linear().col(0), fwd_out = g.T_a_b.linear().col(0);
  EXPECT_NEAR(std::atan2(fwd_out.y(), fwd_out.x()), std::atan2(fwd_in.y(), fwd_in.x()), 0.01 * kDeg);
}

// Nothing to lay on, or a correction larger than a plane fit's error: the key-point pose is kept; the
// second disagrees (the matcher then refuses the pose).
TEST(AlignGround, KeepsThePoseWithoutOverlapOrWhenTheGroundDisagrees) {
  const Pose T_w_a = sensor_pose(0, 1, 0, 0, 0), T_w_b = sensor_pose(9, -0.5, 6, 0, 0);
  const GroundAlignConfig cfg;
  const GroundHeights ha = ground_heights(crowned_street(T_w_a, 1), cfg);
  const GroundHeights hb = ground_heights(crowned_street(T_w_b, 2), cfg);
  const Pose T_true = T_w_a.inverse() * T_w_b;

  Pose far = T_true;  // B laid 200 m away: no cell overlaps
  far.translation().x() += 200;
  GroundAlignment g = align_ground(ha, hb, far, cfg);
  EXPECT_FALSE(g.applied);
  EXPECT_FALSE(g.disagrees);  // nothing to compare: the matcher keeps the key-point pose
  EXPECT_EQ(g.cells, 0);
  EXPECT_TRUE(g.T_a_b.isApprox(far));

  Pose tilted = T_true;  // 7 deg of roll: above max_correction_deg (5)
  tilted.linear() = Eigen::AngleAxisd(7 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix() * T_true.linear();
  g = align_ground(ha, hb, tilted, cfg);
  EXPECT_FALSE(g.applied);
  EXPECT_TRUE(g.disagrees);  // the matcher refuses such a pose (PoseStatus::ground_disagrees)
  EXPECT_TRUE(g.T_a_b.isApprox(tilted));
  GroundAlignConfig wide = cfg;  // allowed a larger correction, the same rounds bring it back
  wide.max_correction_deg = 10, wide.initial_inlier = 3.0, wide.iterations = 6;
  g = align_ground(ha, hb, tilted, wide);
  EXPECT_TRUE(g.applied);
  EXPECT_LT(angle_deg(g.T_a_b, T_true), 0.05);

  g = align_ground(ha, GroundHeights{}, T_true, cfg);
  EXPECT_FALSE(g.applied);
  EXPECT_FALSE(g.disagrees);
  EXPECT_FALSE(align_ground(ha, hb, T_true, cfg).disagrees);
}

// The local ground at a spot (the structure key-points' height reference with keypoints.structure.local_ground):
// the road's from two viewpoints 9 m apart on a crowned road, where the scans' planes are off by the crown.
TEST(GroundHeights, LocalGroundIsTheSameSpotFromTwoViewpoints) {
  const Pose T_w_a = sensor_pose(0, 1, 0, 0.3, -0.2), T_w_b = sensor_pose(9, -0.5, 6, -0.4, 0.5);
  const GroundAlignConfig cfg;
  double worst_local = 0, worst_plane = 0;
  for (const Eigen::Vector2d& spot : {Eigen::Vector2d(10, 8.3), Eigen::Vector2d(5, -8.3), Eigen::Vector2d(20, 0.2)}) {
    double local[2], plane[2];
    int s = 0;
    for (const Pose& T_w_s : {T_w_a, T_w_b}) {
      const PointCloud scan = crowned_street(T_w_s, unsigned(s + 1));
      const Eigen::Vector3f p = fit_ground_plane(scan, Grid2(2.f, 40.f), 0.25f, 0.f, 40.f);
      const GroundHeights h = ground_heights(scan, p, 1.f, 0.2f, 40.f, 3);
      // The spot in the sensor frame (its z on the road does not matter: only x, y are looked up).
      const Eigen::Vector3d q = T_w_s.inverse() * Eigen::Vector3d(spot.x(), spot.y(), road_z(spot.x(), spot.y()));
      const auto world_z = [&](float z) { return (T_w_s * Eigen::Vector3d(q.x(), q.y(), z)).z(); };
      local[s] = world_z(h.local_ground(float(q.x()), float(q.y()), p, 1));
      plane[s] = world_z(p.x() * float(q.x()) + p.y() * float(q.y()) + p.z());
      worst_local = std::max(worst_local, std::abs(local[s] - road_z(spot.x(), spot.y())));
      worst_plane = std::max(worst_plane, std::abs(plane[s] - road_z(spot.x(), spot.y())));
      ++s;
    }
    EXPECT_LT(std::abs(local[0] - local[1]), 0.03);
  }
  std::printf("local ground within %.3f m of the road; the planes up to %.3f m off there\n", worst_local, worst_plane);
  EXPECT_LT(worst_local, 0.04);
  EXPECT_GT(worst_plane, 0.08);  // what the local ground is for
}

// Plane-free heights (surface "lowest", the default): every cell's own surface, the road on the embankment
// and the terrain below it alike; a plane's band holds one of the two.
TEST(GroundHeights, TheLowestSurfaceCoversAnEmbankmentAndTheTerrainBelow) {
  const Pose T_w_s = sensor_pose(0, 0, 0, 0, 0);
  const PointCloud scan = embankment(T_w_s, 1);
  GroundAlignConfig cfg;
  ASSERT_EQ(cfg.surface, "lowest");
  const GroundHeights h = ground_heights(scan, cfg);
  int road = 0, terrain = 0;
  double worst = 0;
  for (const Eigen::Vector3d& w : world_cells(h, T_w_s)) {
    if (std::abs(w.y()) > 5.5 && std::abs(w.y()) < 9.5) continue;  // cells on the bank
    worst = std::max(worst, std::abs(w.z() - embankment_z(w.x(), w.y())));
    ++(std::abs(w.y()) < 6 ? road : terrain);
  }
  EXPECT_GT(road, 700);      // 80 m x 11 m
  EXPECT_GT(terrain, 2500);  // most of the rest of the 40 m disc
  EXPECT_LT(worst, 0.12);    // the points within 0.2 m above the cell's second-lowest: their median
  cfg.surface = "plane";
  const GroundHeights hp = ground_heights(scan, cfg);
  int plane_cells = 0;
  for (const float z : hp.z) plane_cells += std::isfinite(z) ? 1 : 0;
  EXPECT_LT(plane_cells, terrain + road / 2) << "the plane's band holds the terrain or the road, not both";
}

// A key-point pose 3 deg and 1.4 m off in roll and z (what the structure key-points' heights above two
// different planes gave on the held-out embankment world 22): the first round's wide band finds the ground,
// the narrowing rounds fit it. With one narrow band and the earlier 2 deg / 0.5 m bounds it was kept.
TEST(AlignGround, BringsBackAPoseDegreesOffOnAnEmbankment) {
  const Pose T_w_a = sensor_pose(0, 0, 0, 0.3, -0.2), T_w_b = sensor_pose(9, 0.5, 4, -0.4, 0.5);
  const GroundAlignConfig cfg;
  const GroundHeights ha = ground_heights(embankment(T_w_a, 1), cfg);
  const GroundHeights hb = ground_heights(embankment(T_w_b, 2), cfg);
  const Pose T_true = T_w_a.inverse() * T_w_b;
  Pose C = Pose::Identity();  // the error: the inverse of a correction of the step's form (roll about A's origin, z)
  C.linear() = Eigen::AngleAxisd(-3 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  C.translation() = Eigen::Vector3d(0, 0, 1.4);
  const Pose T_in = C.inverse() * T_true;
  const GroundAlignment g = align_ground(ha, hb, T_in, cfg);
  ASSERT_TRUE(g.applied) << g.cells << " cells, correction " << g.correction_deg << " deg";
  EXPECT_LT(angle_deg(g.T_a_b, T_true), 0.05);
  EXPECT_LT(std::abs(g.T_a_b.translation().z() - T_true.translation().z()), 0.02);
  EXPECT_LT((g.T_a_b.translation() - T_true.translation()).head<2>().norm(), 0.05);

  GroundAlignConfig narrow = cfg;
  narrow.initial_inlier = 0, narrow.iterations = 3, narrow.max_correction_deg = 2, narrow.max_correction_z = 0.5;
  EXPECT_FALSE(align_ground(ha, hb, T_in, narrow).applied);
}

// A road over a crest (a vertical curve of 1250 m radius) with a 2 % cross slope, from two viewpoints 12 m
// apart: each scan's plane takes the crest's slope under its own viewpoint, so at spots 15-25 m out the two
// planes differ by more than the key-points' 0.1 m; the quadratic through the same cells is the same surface
// from both (keypoints.structure.quadratic_ground, the structure key-points' height reference).
TEST(GroundFit, AQuadraticTakesACrestTheSameFromTwoViewpoints) {
  const auto crest_z = [](double x, double y) { return -0.0004 * x * x + 0.02 * y; };
  const auto scan_of = [&](const Pose& T_w_s, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::normal_distribution<double> noise(0, 0.02);  // the HDL-64E's range noise, about
    PointCloud c;
    sample_world(c, T_w_s, rng, 120000, [&](double x, std::mt19937& r) {
      const double y = 40 * u(r);
      return Eigen::Vector3d(x, y, crest_z(x, y) + noise(r));
    });
    return c;
  };
  const auto pose_at = [&](double x, double y, double yaw_deg) {
    Pose T = sensor_pose(x, y, yaw_deg, 0.2, std::atan(2 * 0.0004 * x) / kDeg);  // pitched along the crest
    T.translation().z() = crest_z(x, y) + 1.73;
    return T;
  };
  const Pose T_w_a = pose_at(-6, 0.5, 0), T_w_b = pose_at(6, -0.3, 4);
  const std::array<Pose, 2> views = {T_w_a, T_w_b};
  const auto fits = fit_views(views, scan_of, 7, GroundModel{});
  const auto spots = spots_on({{20, 10}, {-20, -12}, {0, 22}, {24, -8}}, crest_z);
  const TwoViews quadratic = compare_views(fits, views, spots, quadratic_of), plane = compare_views(fits, views, spots, plane_of);
  std::printf("between the two viewpoints: quadratics %.3f m, planes %.3f m apart; quadratic within %.3f m of the crest\n",
              quadratic.apart, plane.apart, quadratic.from_truth);
  EXPECT_LT(quadratic.apart, 0.03);
  // The lowest point of a 2 m cell lies a few noise sigmas below the surface: the fit is the crest's shape,
  // a few centimetres low.
  EXPECT_LT(quadratic.from_truth, 0.08);
  EXPECT_GT(plane.apart, 0.1);  // what the quadratic is for

  // Without it, the quadratic is the plane; with too few cells, too.
  const PointCloud scan = scan_of(T_w_a, 7);
  const GroundFit flat = fit_ground(scan, Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, false);
  EXPECT_FLOAT_EQ(flat.quadratic.z(13.f, -4.f), plane_z(flat.plane, 13.f, -4.f));
  PointCloud sparse(scan.begin(), scan.begin() + 8);
  const GroundFit few = fit_ground(sparse, Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, true);
  EXPECT_FLOAT_EQ(few.quadratic.z(13.f, -4.f), plane_z(few.plane, 13.f, -4.f));
}

// Rolling country (swells of 0.5 m over 50-60 m) with trees on it, from two viewpoints 12 m apart: one
// quadratic over 80 m bends differently under each viewpoint, the smooth grid through the same cells
// (keypoints.structure.ground_grid_spacing, the structure key-points' height reference) follows the swells
// and is the same surface from both. Measured: grids 0.04 m apart at spots 15-25 m out, quadratics 0.87 m.
TEST(GroundFit, AGridFollowsRollingGroundTheSameFromTwoViewpoints) {
  const auto hill_z = [](double x, double y) {
    return 0.5 * std::sin(2 * M_PI * x / 60) + 0.4 * std::cos(2 * M_PI * (y + 7) / 50) + 0.01 * x;
  };
  const auto slope_x = [](double x) { return 0.5 * 2 * M_PI / 60 * std::cos(2 * M_PI * x / 60) + 0.01; };
  const auto scan_of = [&](const Pose& T_w_s, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::normal_distribution<double> noise(0, 0.02);
    PointCloud c;
    sample_world(c, T_w_s, rng, 120000, [&](double x, std::mt19937& r) {
      const double y = 40 * u(r);
      return Eigen::Vector3d(x, y, hill_z(x, y) + noise(r));
    });
    for (int t = -4; t <= 4; ++t)  // trunks every 10 m along y = 12: points above the ground, never its lowest
      sample_world(c, T_w_s, rng, 600, [&](double, std::mt19937& r) {
        const double x = 10.0 * t + 0.2 * u(r);
        return Eigen::Vector3d(x, 12 + 0.2 * u(r), hill_z(x, 12) + 0.3 + 2.5 * (0.5 + 0.5 * u(r)));
      });
    return c;
  };
  const auto pose_at = [&](double x, double y, double yaw_deg) {
    Pose T = sensor_pose(x, y, yaw_deg, 0, -std::atan(slope_x(x)) / kDeg);
    T.translation().z() = hill_z(x, y) + 1.73;
    return T;
  };
  const Pose T_w_a = pose_at(-6, 0.5, 0), T_w_b = pose_at(6, -0.3, 4);
  GroundModel model;
  model.grid_spacing = 12.f, model.grid_smoothing = 3.f;
  const std::array<Pose, 2> views = {T_w_a, T_w_b};
  const auto fits = fit_views(views, scan_of, 11, model);
  ASSERT_FALSE(fits[0].grid.empty() || fits[1].grid.empty());
  const auto spots = spots_on({{20, 10}, {-20, -12}, {0, 22}, {24, -8}, {-15, 18}}, hill_z);
  const TwoViews grid = compare_views(fits, views, spots, surface_of), quadratic = compare_views(fits, views, spots, quadratic_of);
  std::printf("between the two viewpoints: grids %.3f m, quadratics %.3f m apart; grid within %.3f m of the hills\n",
              grid.apart, quadratic.apart, grid.from_truth);
  EXPECT_LT(grid.apart, 0.05);
  // The smoothing flattens the swells' crests and troughs by ~0.1-0.15 m (0.9 m from crest to trough here),
  // the same from both viewpoints: the key-points need the same surface, not the true one.
  EXPECT_LT(grid.from_truth, 0.2);
  EXPECT_GT(quadratic.apart, 0.1);  // what the grid is for

  // Without a spacing there is no grid, and the surface is the quadratic; with too few cells, too.
  const PointCloud scan = scan_of(T_w_a, 11);
  const GroundFit quad = fit_ground(scan, Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, true);
  EXPECT_TRUE(quad.grid.empty());
  EXPECT_FLOAT_EQ(quad.z(13.f, -4.f), quad.quadratic.z(13.f, -4.f));
  PointCloud sparse(scan.begin(), scan.begin() + 8);
  const GroundFit few = fit_ground(sparse, Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, model);
  EXPECT_TRUE(few.grid.empty());
  EXPECT_FLOAT_EQ(few.z(13.f, -4.f), few.quadratic.z(13.f, -4.f));
}

// Ground only along a 0.6 m strip: the quadratic across it is undetermined, and the fit keeps the plane
// rather than a surface that bends away from the strip (0.2 m at 6 m without the conditioning test, 1 m for
// a 0.2 m strip).
TEST(GroundFit, AStripOfGroundKeepsThePlane) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, 0.02);
  PointCloud scan;
  for (int k = 0; k < 40000; ++k) {
    const double x = 40 * u(rng), y = 0.3 * u(rng);
    scan.push_back({float(x), float(y), float(-1.73 + 0.01 * x + noise(rng)), 0.f});
  }
  const GroundFit fit = fit_ground(scan, Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, true);
  for (const float y : {-6.f, 0.f, 6.f})
    EXPECT_NEAR(fit.quadratic.z(20.f, y), plane_z(fit.plane, 20.f, y), 0.05) << "y " << y << " quad " << fit.quadratic.q.transpose();
  EXPECT_NEAR(fit.quadratic.z(20.f, 0.f), -1.73f + 0.2f, 0.06);
  // The grid across the strip: its second differences carry the strip's slope out linearly, and the pull
  // to the start surface (here the plane) holds the roll, which the strip does not fix.
  GroundModel model;
  model.grid_spacing = 12.f, model.grid_smoothing = 3.f;
  const GroundFit grid = fit_ground(scan, Grid2(2.f, 40.f), 0.25f, 3.f, 40.f, model);
  ASSERT_FALSE(grid.grid.empty());
  for (const float y : {-6.f, 0.f, 6.f}) EXPECT_NEAR(grid.z(20.f, y), plane_z(fit.plane, 20.f, y), 0.05) << "y " << y;
}
