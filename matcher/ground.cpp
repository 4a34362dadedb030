#include "matcher/ground.hpp"

#include <Eigen/Dense>  // LDLT of the fits
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace sp {

namespace {

// The lowest point of each cell of g, of the points at min_range-max_range in x-y.
std::vector<Eigen::Vector3f> lowest_points(const PointCloud& cloud, const Grid2& g, float min_range, float max_range) {
  std::vector<Eigen::Vector3f> low(g.size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()));
  const float r0 = min_range * min_range, r1 = max_range * max_range;
  for (const auto& p : cloud) {
    const float r2 = p.x * p.x + p.y * p.y;
    if (!(r2 >= r0 && r2 <= r1) || !std::isfinite(p.z)) continue;
    const int c = g.at(p.x, p.y);
    if (c >= 0 && p.z < low[std::size_t(c)].z()) low[std::size_t(c)] = p.xyz();
  }
  std::vector<Eigen::Vector3f> cells;
  for (const auto& v : low)
    if (std::isfinite(v.z())) cells.push_back(v);
  return cells;
}

Eigen::Vector3f plane_through(const std::vector<Eigen::Vector3f>& cells, float inlier) {
  Eigen::Vector3f plane(0, 0, 0);
  if (cells.size() < 3) return plane;
  // Start: level, at the 20th percentile of the cell minima (most cells of a street are ground; the lowest
  // ones can be noise below it).
  std::vector<float> zs;
  for (const auto& v : cells) zs.push_back(v.z());
  std::nth_element(zs.begin(), zs.begin() + long(zs.size() / 5), zs.end());
  plane.z() = zs[zs.size() / 5];
  for (const float tol : {2.f * inlier, inlier, inlier}) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    int used = 0;
    for (const auto& v : cells) {
      if (std::abs(v.z() - plane_z(plane, v.x(), v.y())) > tol) continue;
      const Eigen::Vector3d q(v.x(), v.y(), 1.0);
      A += q * q.transpose(), b += q * double(v.z()), ++used;
    }
    if (used < 3) break;
    plane = A.ldlt().solve(b).cast<float>();
  }
  return plane;
}

GroundQuadratic quadratic_through(const std::vector<Eigen::Vector3f>& cells, const Eigen::Vector3f& plane,
                                  float inlier) {
  GroundQuadratic quad = GroundQuadratic::from_plane(plane);
  constexpr int kMinCells = 12;  // twice the unknowns
  for (int round = 0; round < 3; ++round) {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    for (const auto& v : cells) {
      const auto q = GroundQuadratic::basis(v.x(), v.y());
      if (std::abs(double(v.z()) - quad.q.dot(q)) > inlier) continue;
      A += q * q.transpose(), b += q * double(v.z()), ++used;
    }
    if (used < kMinCells) break;
    // Solved in units of 40 m, where the six columns are of one size; cells (nearly) on a line or a conic
    // leave the quadratic undetermined across it, and the plane stays.
    constexpr double u = 1.0 / 40.0;
    Eigen::Matrix<double, 6, 1> d;  // basis(x / 40, y / 40) = d .* basis(x, y)
    d << 1, u, u, u * u, u * u, u * u;
    const Eigen::Matrix<double, 6, 6> As = d.asDiagonal() * A * d.asDiagonal();
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(As);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-6)) break;
    quad.q = d.asDiagonal() * ldlt.solve(d.asDiagonal() * b);
  }
  return quad;
}

// Bilinear interpolation on a GroundGrid: the four nodes around (x, y) and their weights, clamped to the grid.
struct Bilinear {
  int node[4];
  float w[4];
  float of(const std::vector<float>& h) const {  // the interpolated value of node values h
    float z = 0;
    for (int a = 0; a < 4; ++a) z += w[a] * h[std::size_t(node[a])];
    return z;
  }
};
Bilinear bilinear(const GroundGrid& g, float x, float y) {
  const float u = std::clamp((x + g.extent) / g.spacing, 0.f, float(g.n - 1));
  const float v = std::clamp((y + g.extent) / g.spacing, 0.f, float(g.n - 1));
  const int i = std::min(int(u), g.n - 2), j = std::min(int(v), g.n - 2);
  const float fu = u - float(i), fv = v - float(j);
  const int k = j * g.n + i;
  return {{k, k + 1, k + g.n, k + g.n + 1}, {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv}};
}

GroundGrid grid_through(const std::vector<Eigen::Vector3f>& cells, const GroundQuadratic& start, float inlier,
                        float spacing, float smoothing, float half_width) {
  GroundGrid grid;
  grid.spacing = spacing;
  grid.n = std::max(2, int(std::ceil(2 * half_width / spacing)) + 1);
  grid.extent = 0.5f * float(grid.n - 1) * spacing;
  const int n = grid.n, N = n * n;
  // Smoothness: (h[k - s] - 2 h[k] + h[k + s])^2 along x (s = 1) and y (s = n) at the inner nodes, and a
  // faint pull to the start surface so that a strip of cells leaves no plane undetermined across it.
  constexpr double kPull = 1e-3;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(N, N);
  Eigen::VectorXd r0 = Eigen::VectorXd::Zero(N);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int k = j * n + i;
      for (const int s : {1, n}) {
        if ((s == 1 && (i == 0 || i == n - 1)) || (s == n && (j == 0 || j == n - 1))) continue;
        const int idx[3] = {k - s, k, k + s};
        const double c[3] = {1, -2, 1};
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) R(idx[a], idx[b]) += double(smoothing) * c[a] * c[b];
      }
      R(k, k) += kPull;
      r0(k) = kPull * double(start.z(float(i) * spacing - grid.extent, float(j) * spacing - grid.extent));
    }
  constexpr int kMinCells = 12;
  bool fitted = false;
  for (const float tol : {4.f * inlier, 2.f * inlier, inlier}) {
    Eigen::MatrixXd A = R;
    Eigen::VectorXd b = r0;
    int used = 0;
    for (const auto& v : cells) {
      const Bilinear bl = bilinear(grid, v.x(), v.y());
      const float z0 = fitted ? bl.of(grid.h) : start.z(v.x(), v.y());
      if (std::abs(v.z() - z0) > tol) continue;
      for (int a = 0; a < 4; ++a) {
        b(bl.node[a]) += double(bl.w[a]) * double(v.z());
        for (int c = 0; c < 4; ++c) A(bl.node[a], bl.node[c]) += double(bl.w[a]) * double(bl.w[c]);
      }
      ++used;
    }
    if (used < kMinCells) break;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::VectorXd h = ldlt.solve(b);
    if (!h.allFinite()) break;
    grid.h.assign(h.data(), h.data() + N);
    fitted = true;
  }
  if (!fitted) return {};
  return grid;
}

}  // namespace

float GroundGrid::z(float x, float y) const { return bilinear(*this, x, y).of(h); }

Eigen::Vector3f fit_ground_plane(const PointCloud& cloud, const Grid2& g, float inlier, float min_range,
                                 float max_range) {
  return plane_through(lowest_points(cloud, g, min_range, max_range), inlier);
}

GroundFit fit_ground(const PointCloud& cloud, const Grid2& g, float inlier, float min_range, float max_range,
                     const GroundModel& model) {
  const std::vector<Eigen::Vector3f> cells = lowest_points(cloud, g, min_range, max_range);
  GroundFit fit;
  fit.plane = plane_through(cells, inlier);
  fit.quadratic =
      model.quadratic ? quadratic_through(cells, fit.plane, inlier) : GroundQuadratic::from_plane(fit.plane);
  if (model.grid_spacing > 0)
    fit.grid = grid_through(cells, fit.quadratic, inlier, model.grid_spacing, model.grid_smoothing, max_range);
  return fit;
}

GroundHeights ground_heights(const PointCloud& cloud, const GroundAlignConfig& cfg) {
  const float range = float(cfg.max_range);
  if (cfg.surface == "lowest") return lowest_surface_heights(cloud, float(cfg.cell), float(cfg.band), range, cfg.min_points);
  const Eigen::Vector3f plane =
      fit_ground_plane(cloud, Grid2(float(cfg.plane_cell), range), float(cfg.plane_inlier), 0.f, range);
  return ground_heights(cloud, plane, float(cfg.cell), float(cfg.band), range, cfg.min_points);
}

namespace {

// The z of the points within max_range in x-y that `keep` accepts, grouped by cell of `grid` (a counting
// sort): cell c's values are z[start[c] .. start[c + 1]).
struct CellValues {
  std::vector<int> start;
  std::vector<float> z;
};

template <class Keep>
CellValues cell_values(const PointCloud& cloud, const Grid2& grid, float max_range, Keep keep) {
  const std::size_t nc = grid.size();
  std::vector<int> cell_of;
  std::vector<float> zs;
  cell_of.reserve(cloud.size()), zs.reserve(cloud.size());
  CellValues out;
  out.start.assign(nc + 1, 0);
  const float r1 = max_range * max_range;
  for (const auto& p : cloud) {
    if (!std::isfinite(p.z) || p.x * p.x + p.y * p.y > r1 || !keep(p)) continue;
    const int c = grid.at(p.x, p.y);
    if (c < 0) continue;
    cell_of.push_back(c), zs.push_back(p.z), ++out.start[std::size_t(c) + 1];
  }
  for (std::size_t c = 0; c < nc; ++c) out.start[c + 1] += out.start[c];
  out.z.resize(zs.size());
  std::vector<int> fill(out.start.begin(), out.start.end() - 1);
  for (std::size_t k = 0; k < zs.size(); ++k) out.z[std::size_t(fill[std::size_t(cell_of[k])]++)] = zs[k];
  return out;
}

}  // namespace

GroundHeights ground_heights(const PointCloud& cloud, const Eigen::Vector3f& plane, float cell, float band,
                             float max_range, int min_points) {
  GroundHeights out;
  out.grid = Grid2(cell, max_range);
  // The band's points a cell, then each cell's median.
  CellValues v = cell_values(cloud, out.grid, max_range,
                             [&](const auto& p) { return std::abs(p.z - plane_z(plane, p.x, p.y)) <= band; });
  out.z.assign(out.grid.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t c = 0; c < out.grid.size(); ++c) {
    const int n = v.start[c + 1] - v.start[c];
    if (n < min_points) continue;
    float* first = v.z.data() + v.start[c];
    std::nth_element(first, first + n / 2, first + n);
    out.z[c] = first[n / 2];
  }
  return out;
}

GroundHeights lowest_surface_heights(const PointCloud& cloud, float cell, float band, float max_range,
                                     int min_points) {
  GroundHeights out;
  out.grid = Grid2(cell, max_range);
  // Every point a cell; then per cell the floor (second-lowest z: one stray point below the ground is
  // common, two rarely) and the median of the points within `band` above it.
  CellValues v = cell_values(cloud, out.grid, max_range, [](const auto&) { return true; });
  out.z.assign(out.grid.size(), std::numeric_limits<float>::quiet_NaN());
  const int floor_rank = min_points > 1 ? 1 : 0;
  for (std::size_t c = 0; c < out.grid.size(); ++c) {
    const int n = v.start[c + 1] - v.start[c];
    if (n < min_points) continue;
    float* first = v.z.data() + v.start[c];
    std::nth_element(first, first + floor_rank, first + n);
    const float top = first[floor_rank] + band;
    float* end = std::partition(first, first + n, [top](float z) { return z <= top; });
    const int m = int(end - first);
    if (m < min_points) continue;
    std::nth_element(first, first + m / 2, end);
    out.z[c] = first[m / 2];
  }
  return out;
}

float GroundHeights::local_ground(float x, float y, const Eigen::Vector3f& plane, int reach) const {
  const float at = plane_z(plane, x, y);
  if (empty()) return at;
  std::vector<float> offsets;
  const int ci = grid.ix(x), cj = grid.ix(y);
  for (int j = cj - reach; j <= cj + reach; ++j)
    for (int i = ci - reach; i <= ci + reach; ++i) {
      if (i < 0 || j < 0 || i >= grid.n || j >= grid.n) continue;
      const float h = z[std::size_t(j * grid.n + i)];
      if (std::isfinite(h)) offsets.push_back(h - plane_z(plane, grid.centre(i), grid.centre(j)));
    }
  if (offsets.empty()) return at;
  std::nth_element(offsets.begin(), offsets.begin() + long(offsets.size() / 2), offsets.end());
  return at + offsets[offsets.size() / 2];
}

GroundAlignment align_ground(const GroundHeights& a, const GroundHeights& b, const Pose& T_a_b,
                             const GroundAlignConfig& cfg) {
  GroundAlignment out;
  out.T_a_b = T_a_b;
  if (a.empty() || b.empty()) return out;
  // B's ground as points at its cells' centres.
  std::vector<Eigen::Vector3d> pb;
  for (int j = 0; j < b.grid.n; ++j)
    for (int i = 0; i < b.grid.n; ++i) {
      const float z = b.z[std::size_t(j * b.grid.n + i)];
      if (std::isfinite(z)) pb.emplace_back(b.grid.centre(i), b.grid.centre(j), z);
    }
  Pose T = T_a_b;
  std::vector<Eigen::Vector3d> res;  // x, y in A, residual
  std::vector<double> rs;
  const double first_band = std::max(cfg.initial_inlier, cfg.inlier);
  for (int it = 0; it < cfg.iterations; ++it) {
    const double band = cfg.iterations > 1 ? first_band * std::pow(cfg.inlier / first_band, double(it) / (cfg.iterations - 1))
                                           : cfg.inlier;
    res.clear(), rs.clear();
    for (const Eigen::Vector3d& p : pb) {
      const Eigen::Vector3d q = T * p;
      const int c = a.grid.at(float(q.x()), float(q.y()));
      if (c < 0 || !std::isfinite(a.z[std::size_t(c)])) continue;
      res.emplace_back(q.x(), q.y(), double(a.z[std::size_t(c)]) - q.z());
      rs.push_back(res.back().z());
    }
    if (int(rs.size()) < cfg.min_cells) return out;
    std::nth_element(rs.begin(), rs.begin() + long(rs.size() / 2), rs.end());
    const double median = rs[rs.size() / 2];
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    int used = 0;
    for (const Eigen::Vector3d& r : res) {
      if (std::abs(r.z() - median) > band) continue;
      const Eigen::Vector3d row(r.y(), -r.x(), 1.0);  // dz = w_x y - w_y x + t_z
      A += row * row.transpose(), rhs += row * r.z(), ++used;
    }
    if (used < cfg.min_cells) {
      out.disagrees = true;
      return out;
    }
    const Eigen::Vector3d x = A.ldlt().solve(rhs);
    if (!x.allFinite()) return out;
    const Eigen::Vector3d w(x(0), x(1), 0.0);
    Pose C = Pose::Identity();
    if (w.norm() > 0) C.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    C.translation() = Eigen::Vector3d(0, 0, x(2));
    T = C * T;
    out.cells = used;
  }
  const Pose D = T * T_a_b.inverse();
  out.correction_deg = Eigen::AngleAxisd(D.linear()).angle() * 180.0 / M_PI;
  out.correction_z = D.translation().z();
  if (out.correction_deg > cfg.max_correction_deg || std::abs(out.correction_z) > cfg.max_correction_z) {
    out.disagrees = true;
    return out;
  }
  out.T_a_b = T;
  out.applied = true;
  return out;
}

}  // namespace sp
