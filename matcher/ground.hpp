#pragma once
// The ground of a scan, for two uses:
// - the surface that the structure key-points stand on (matcher/structure_keypoints.hpp): a quadratic
//   through the cells' lowest points, the plane z = g0 x + g1 y + g2 through them, or with
//   keypoints.structure.local_ground the local ground from the cell heights below;
// - the ground step of the pose (pose.ground, GroundAlignConfig): a key-point pose gets its roll, pitch and z
//   from laying B's ground heights onto A's, the split of LeGO-LOAM's two-step optimisation (ground for
//   [t_z, roll, pitch], structure for [t_x, t_y, yaw]).
//
// Why the second: a structure key-point's z is a fixed height above its scan's fitted plane, and a crowned
// road or a verge tilts that plane differently from every viewpoint. On the real drive kitti_raw 81 the two
// scans' key-point heights disagree by a tilt of 0.2-1.0 deg under the pseudo ground truth, while their
// ground surfaces agree within 0.14 deg (docs/matcher.md, "The pose's ground step").
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "common/point_cloud.hpp"
#include "common/pose.hpp"
#include "matcher/matcher_config.hpp"

namespace sp {

// A dense x-y grid over [-extent, extent]^2.
struct Grid2 {
  float cell = 1, extent = 0;
  int n = 0;
  Grid2() = default;
  Grid2(float cell_size, float half_width) : cell(cell_size), extent(half_width) {
    n = std::max(1, int(std::ceil(2 * half_width / cell_size)));
  }
  int ix(float v) const { return int(std::floor((v + extent) / cell)); }
  int at(float x, float y) const {
    const int i = ix(x), j = ix(y);
    return i < 0 || j < 0 || i >= n || j >= n ? -1 : j * n + i;
  }
  float centre(int i) const { return (float(i) + 0.5f) * cell - extent; }
  std::size_t size() const { return std::size_t(n) * std::size_t(n); }
};

// The plane z = g0 x + g1 y + g2 at (x, y).
inline float plane_z(const Eigen::Vector3f& g, float x, float y) { return g.x() * x + g.y() * y + g.z(); }

// z = g0 x + g1 y + g2 through the lowest point of each cell of g (points at min_range-max_range in x-y),
// refitted twice on the cells within `inlier` of it (the first round 2 x inlier): cars and walls fill whole
// cells and have no ground in them. Level through the origin when fewer than 3 cells have points.
Eigen::Vector3f fit_ground_plane(const PointCloud& cloud, const Grid2& g, float inlier, float min_range,
                                 float max_range);

// A quadratic ground z = q0 + q1 x + q2 y + q3 x^2 + q4 x y + q5 y^2: a road's crest, sag and cross slope,
// which one plane takes differently from every viewpoint.
struct GroundQuadratic {
  Eigen::Matrix<double, 6, 1> q = Eigen::Matrix<double, 6, 1>::Zero();
  static Eigen::Matrix<double, 6, 1> basis(double x, double y) {
    Eigen::Matrix<double, 6, 1> b;
    b << 1, x, y, x * x, x * y, y * y;
    return b;
  }
  static GroundQuadratic from_plane(const Eigen::Vector3f& plane) {  // z = g0 x + g1 y + g2
    GroundQuadratic g;
    g.q(0) = plane.z(), g.q(1) = plane.x(), g.q(2) = plane.y();
    return g;
  }
  float z(float x, float y) const { return float(q.dot(basis(x, y))); }
};

// A smooth height field: heights on the nodes of a square grid (`spacing` apart, +-extent in x and y),
// bilinear between them and held at the border beyond. Rolling country and a road's verges bend more
// than one quadratic over 80 m can, and each viewpoint's quadratic then bends differently.
struct GroundGrid {
  float spacing = 0, extent = 0;
  int n = 0;             // nodes a side; 0: no grid
  std::vector<float> h;  // n x n heights, node (i, j) at h[j * n + i] (i along x)
  bool empty() const { return n == 0; }
  float z(float x, float y) const;
};

// The options of fit_ground beyond the plane.
struct GroundModel {
  bool quadratic = true;       // the quadratic through the plane's cells (else the plane as a quadratic)
  float grid_spacing = 0;      // m; > 0: a GroundGrid of this spacing from the quadratic (or plane)
  float grid_smoothing = 3.f;  // weight of the grid's second differences against one cell's height
};

// The plane of fit_ground_plane and, with model.quadratic, the quadratic through the same lowest points of
// the cells, starting from the plane: three rounds on the cells within `inlier` of the surface (the plane
// itself while fewer than 12 cells are within; without it, the plane as a quadratic). With
// model.grid_spacing, the grid through the same cells from that surface: least squares on the cells within
// 4, 2, then 1 x `inlier` of the last surface, with the second differences of neighbouring nodes as the
// smoothness term (none where fewer than 12 cells are within: the quadratic stays).
struct GroundFit {
  Eigen::Vector3f plane = Eigen::Vector3f::Zero();
  GroundQuadratic quadratic;
  GroundGrid grid;
  // The surface: the grid when there is one, else the quadratic.
  float z(float x, float y) const { return grid.empty() ? quadratic.z(x, y) : grid.z(x, y); }
};
GroundFit fit_ground(const PointCloud& cloud, const Grid2& g, float inlier, float min_range, float max_range,
                     const GroundModel& model);
inline GroundFit fit_ground(const PointCloud& cloud, const Grid2& g, float inlier, float min_range, float max_range,
                            bool quadratic) {
  GroundModel model;
  model.quadratic = quadratic;
  return fit_ground(cloud, g, inlier, min_range, max_range, model);
}

// Ground heights: the median z of the points within cfg.band of the scan's plane, a cell of cfg.cell up to
// cfg.max_range; NaN where a cell has fewer than cfg.min_points.
struct GroundHeights {
  Grid2 grid;
  std::vector<float> z;
  bool empty() const { return z.empty(); }
  // The median of (height - plane) over the cells within `reach` cells of (x, y) (a square of 2 reach + 1),
  // added to the plane at (x, y): the local ground there, with the plane's slope across the window taken
  // out. The plane itself where no cell has a height.
  float local_ground(float x, float y, const Eigen::Vector3f& plane, int reach) const;
};
GroundHeights ground_heights(const PointCloud& cloud, const GroundAlignConfig& cfg);
// The same about a given plane: cells of `cell` up to max_range, points within `band` of the plane.
GroundHeights ground_heights(const PointCloud& cloud, const Eigen::Vector3f& plane, float cell, float band,
                             float max_range, int min_points);

// Plane-free heights (GroundAlignConfig::surface "lowest"): per cell the median z of the points within `band`
// above its second-lowest point; NaN where fewer than min_points.
GroundHeights lowest_surface_heights(const PointCloud& cloud, float cell, float band, float max_range,
                                     int min_points);

struct GroundAlignment {
  Pose T_a_b = Pose::Identity();  // the input pose when not applied
  bool applied = false;
  int cells = 0;                  // cells of B laid on A's in the last round (0: too few overlapped)
  // Enough overlapped cells, but they do not fit as one surface (fewer than min_cells within a round's
  // band) or need a correction beyond the bounds: the pose does not lay B's ground on A's.
  bool disagrees = false;
  double correction_deg = 0;      // rotation of the correction (roll and pitch about A's origin)
  double correction_z = 0;        // m
};

// The pose's roll, pitch and z from the ground: B's cell heights under T_a_b against A's at the same x-y,
// residual r = z_a - z_b' fitted as r = w_x y - w_y x + t_z (rotation (w_x, w_y, 0) about A's origin, then
// t_z), cfg.iterations rounds on the residuals within a band of their median (cfg.initial_inlier narrowing
// to cfg.inlier). x, y and yaw stay the key-points'.
// Not applied (the input pose returned) with fewer than cfg.min_cells overlapped cells, or a correction larger
// than cfg.max_correction_deg / cfg.max_correction_z (then the ground is not one surface: a ramp, a bridge).
GroundAlignment align_ground(const GroundHeights& a, const GroundHeights& b, const Pose& T_a_b,
                             const GroundAlignConfig& cfg);

}  // namespace sp
