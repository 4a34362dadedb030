#include "data/surface_stats.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include "common/kdtree.hpp"
#include "data/rings.hpp"
#include "data/stats_table.hpp"

namespace sp {

const std::array<const char*, SurfaceStats::kRangeBins> SurfaceStats::kRangeBinNames = {"0-10 m", "10-20 m", "20-40 m",
                                                                                        ">= 40 m"};
namespace {

int range_bin(double r) { return r < 10 ? 0 : r < 20 ? 1 : r < 40 ? 2 : 3; }
int incidence_bin(double cos_incidence) { return cos_incidence >= 0.7 ? 0 : cos_incidence >= 0.3 ? 1 : 2; }

using stats_table::median;

double range_of(const PointXYZI& p) { return std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z); }

// Local planes spanning several rings: residual and dimensionality label of every query's neighbourhood.
void neighbourhood_stats(const PointCloud& cloud, const std::vector<int>& ring_of, const SurfaceStatsConfig& cfg,
                         SurfaceStats& s) {
  KdTree tree;
  tree.build(cloud);
  const std::size_t k = std::size_t(cfg.max_neighbours);
  std::vector<std::size_t> idx(k);
  std::vector<float> d2(k);
  std::array<std::vector<double>, SurfaceStats::kRangeBins> residuals;
  std::array<double, SurfaceStats::kRangeBins> linear{}, planar{}, scattered{};
  std::array<std::vector<double>, SurfaceStats::kIncidenceBins> by_incidence;
  for (std::size_t i = 0; i < cloud.size(); i += std::size_t(std::max(1, cfg.query_stride))) {
    const double r = range_of(cloud[i]);
    const double radius = std::max(cfg.min_radius, cfg.radius_per_metre * r);
    const std::size_t n = tree.knn_within(cloud[i].xyz(), k, radius * radius, idx.data(), d2.data());
    if (n < std::size_t(cfg.min_neighbours)) continue;
    std::vector<int> rings;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < n; ++j) {
      rings.push_back(ring_of[idx[j]]);
      mean += cloud[idx[j]].xyzd();
    }
    std::sort(rings.begin(), rings.end());
    if (std::unique(rings.begin(), rings.end()) - rings.begin() < cfg.min_rings) continue;
    mean /= double(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < n; ++j) {
      const Eigen::Vector3d d = cloud[idx[j]].xyzd() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / double(n));
    const Eigen::Vector3d ev = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();  // ascending: s3, s2, s1
    const double s1 = std::max(ev[2], 1e-9), s2 = ev[1], s3 = ev[0];
    const double a1 = (s1 - s2) / s1, a2 = (s2 - s3) / s1, a3 = s3 / s1;
    const int b = range_bin(r);
    s.queries[std::size_t(b)] += 1;
    if (a2 >= a1 && a2 >= a3) {
      planar[std::size_t(b)] += 1;
      residuals[std::size_t(b)].push_back(s3);
      if (r >= SurfaceStats::kIncidenceNear && r < SurfaceStats::kIncidenceFar) {
        // The beam's incidence on the local plane: |cos| of the angle between the ray and the normal.
        const double c = std::abs(eig.eigenvectors().col(0).dot(cloud[i].xyzd() / std::max(r, 1e-9)));
        by_incidence[std::size_t(incidence_bin(c))].push_back(s3);
      }
    } else if (a1 >= a3) {
      linear[std::size_t(b)] += 1;
    } else {
      scattered[std::size_t(b)] += 1;
    }
  }
  for (std::size_t b = 0; b < SurfaceStats::kRangeBins; ++b) {
    const double q = std::max(1.0, s.queries[b]);
    s.planar_share[b] = planar[b] / q;
    s.linear_share[b] = linear[b] / q;
    s.scattered_share[b] = scattered[b] / q;
    s.plane_residual_median[b] = median(residuals[b]);
  }
  for (std::size_t b = 0; b < SurfaceStats::kIncidenceBins; ++b) {
    s.residual_by_incidence[b] = median(by_incidence[b]);
    s.incidence_planes[b] = double(by_incidence[b].size());
  }
}

// Ring offsets on the road: a robust plane z = a + b x + c y through the lane ahead and behind, then each
// ring's median residual (its offset) and its spread about that median.
void road_ring_stats(const PointCloud& cloud, const std::vector<int>& ring_of, int ring_count,
                     const SurfaceStatsConfig& cfg, SurfaceStats& s) {
  std::vector<std::size_t> road;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    const double ax = std::abs(p.x);
    if (std::abs(p.y) < cfg.road_half_width && ax > cfg.road_near && ax < cfg.road_far && p.z < cfg.road_z_max)
      road.push_back(i);
  }
  if (road.size() < 50) return;
  std::vector<double> zs;
  for (auto i : road) zs.push_back(cloud[i].z);
  Eigen::Vector3d plane(median(zs), 0, 0);  // a, b, c
  auto residual = [&](std::size_t i) { return cloud[i].z - (plane[0] + plane[1] * cloud[i].x + plane[2] * cloud[i].y); };
  for (double band : {3 * cfg.inlier_band, 2 * cfg.inlier_band, cfg.inlier_band, cfg.inlier_band}) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (auto i : road) {
      if (std::abs(residual(i)) > band) continue;
      const Eigen::Vector3d row(1.0, cloud[i].x, cloud[i].y);
      A += row * row.transpose();
      rhs += row * double(cloud[i].z);
    }
    if (A(0, 0) < 20) return;
    plane = A.ldlt().solve(rhs);
  }
  std::vector<std::vector<double>> by_ring(static_cast<std::size_t>(ring_count)), distance_by_ring(by_ring.size());
  for (auto i : road) {
    const double e = residual(i);
    if (std::abs(e) > cfg.inlier_band) continue;
    by_ring[std::size_t(ring_of[i])].push_back(e);
    distance_by_ring[std::size_t(ring_of[i])].push_back(std::hypot(double(cloud[i].x), double(cloud[i].y)));
  }
  std::vector<double> offsets, distances, spreads;
  for (std::size_t k = 0; k < by_ring.size(); ++k) {
    const auto& v = by_ring[k];
    if (int(v.size()) < cfg.min_ring_inliers) continue;
    const double m = median(v);
    std::vector<double> dev;
    for (double e : v) dev.push_back(std::abs(e - m));
    offsets.push_back(m);
    distances.push_back(median(distance_by_ring[k]));
    spreads.push_back(1.4826 * median(dev));
  }
  s.road_rings = int(offsets.size());
  if (offsets.size() < 3) return;
  // What of the offsets is fixed per laser: the road's own shape (grade, crown, dips) changes little
  // between rings 0.3-1 m apart on the ground, so the second difference of the offsets, ordered by
  // distance, keeps only the per-laser part; for independent offsets of std s its std is s sqrt(3/2).
  std::vector<std::size_t> order(offsets.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return distances[a] < distances[b]; });
  double mean = 0, var = 0, second = 0;
  for (double o : offsets) mean += o;
  mean /= double(offsets.size());
  for (double o : offsets) var += (o - mean) * (o - mean);
  for (std::size_t k = 1; k + 1 < order.size(); ++k) {
    const double e = offsets[order[k]] - 0.5 * (offsets[order[k - 1]] + offsets[order[k + 1]]);
    second += e * e;
  }
  s.ring_offset_std = std::sqrt(var / double(offsets.size() - 1));
  s.per_laser_offset_std = std::sqrt(second / double(order.size() - 2) / 1.5);
  s.ring_scatter = median(spreads);
}

// Gaps, depth edges and mixed pixels along each ring, whose points are stored in firing order.
void ring_sequence_stats(const PointCloud& cloud, const std::vector<int>& ring_of, const SurfaceStatsConfig& cfg,
                         SurfaceStats& s) {
  auto azimuth = [&](std::size_t i) { return std::atan2(double(cloud[i].y), double(cloud[i].x)); };
  auto step = [&](std::size_t i) {  // the azimuth step from point i to point i + 1 of the same ring
    double d = std::abs(azimuth(i + 1) - azimuth(i));
    return d > M_PI ? 2 * M_PI - d : d;
  };
  std::vector<double> steps;
  for (std::size_t i = 0; i + 1 < cloud.size(); i += 7)
    if (ring_of[i] == ring_of[i + 1]) steps.push_back(step(i));
  const double column = median(steps);
  s.azimuth_step_deg = column * 180.0 / M_PI;
  if (column <= 0) return;
  double single = 0, short_gap = 0, long_gap = 0, edges = 0, mixed = 0;
  std::vector<long> gap(cloud.size(), 0);  // columns from point i to i + 1 of its ring (0: the ring ends)
  for (std::size_t i = 0; i + 1 < cloud.size(); ++i)
    if (ring_of[i] == ring_of[i + 1]) gap[i] = std::lround(step(i) / column);
  // The jump across each point, between its ring neighbours one column either side (0 where a column is
  // missing). An edge is counted once, at the point where the jump peaks: a sharp edge has two equal peaks
  // (the first is skipped), a mixed pixel one peak with itself in the middle.
  std::vector<double> jump(cloud.size(), 0.0), range(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) range[i] = range_of(cloud[i]);
  for (std::size_t i = 1; i + 1 < cloud.size(); ++i)
    if (gap[i - 1] == 1 && gap[i] == 1) jump[i] = std::abs(range[i + 1] - range[i - 1]);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (gap[i] == 2) single += 1;
    else if (gap[i] >= 3 && gap[i] <= 6) short_gap += 1;
    else if (gap[i] > 6) long_gap += 1;
    if (jump[i] <= cfg.edge_jump || (i > 0 && jump[i] < jump[i - 1]) || (i + 1 < cloud.size() && jump[i] <= jump[i + 1]))
      continue;
    edges += 1;
    if (std::abs(range[i] - 0.5 * (range[i - 1] + range[i + 1])) < 0.25 * jump[i]) mixed += 1;
  }
  const double n = double(cloud.size());
  s.single_gaps = single / n;
  s.short_gaps = short_gap / n;
  s.long_gaps = long_gap / n;
  s.depth_edges = edges / n;
  s.mixed_pixel_share = edges > 0 ? mixed / edges : 0.0;
}

}  // namespace

SurfaceStats compute_surface_stats(const PointCloud& cloud, const SurfaceStatsConfig& cfg) {
  SurfaceStats s;
  if (cloud.size() < 100) return s;
  const RingSplit split = split_rings_by_azimuth(cloud);
  neighbourhood_stats(cloud, split.ring_of_point, cfg, s);
  road_ring_stats(cloud, split.ring_of_point, split.ring_count, cfg, s);
  ring_sequence_stats(cloud, split.ring_of_point, cfg, s);
  double near = 0;
  for (const auto& p : cloud) near += range_of(p) < cfg.near_range ? 1 : 0;
  s.near_share = near / double(cloud.size());
  return s;
}

std::string format_surface_stats(const std::vector<SurfaceStats>& stats) {
  std::string out;
  using stats_table::fmt;
  auto row = [&](const std::string& label, auto value_of) { stats_table::row(out, label, stats, value_of); };
  for (std::size_t b = 0; b < SurfaceStats::kRangeBins; ++b) {
    const std::string at = std::string(" at ") + SurfaceStats::kRangeBinNames[b];
    row("plane residual median (cm)" + at, [&](const SurfaceStats& s) { return fmt("%.2f", 100 * s.plane_residual_median[b]); });
    row("planar / linear / scattered" + at, [&](const SurfaceStats& s) {
      return fmt("%.0f", 100 * s.planar_share[b]) + " / " + fmt("%.0f", 100 * s.linear_share[b]) + " / " +
             fmt("%.0f %%", 100 * s.scattered_share[b]);
    });
  }
  // One value an incidence bin, " / " between them.
  const auto by_incidence = [&](const std::array<double, SurfaceStats::kIncidenceBins>& v, const char* format,
                                double scale) {
    std::string cell;
    for (std::size_t b = 0; b < v.size(); ++b) cell += (b ? " / " : "") + fmt(format, scale * v[b]);
    return cell;
  };
  row("plane residual median (cm) at 10-40 m by incidence: facing / oblique / grazing",
      [&](const SurfaceStats& s) { return by_incidence(s.residual_by_incidence, "%.2f", 100); });
  row("planes at 10-40 m by incidence: facing / oblique / grazing",
      [&](const SurfaceStats& s) { return by_incidence(s.incidence_planes, "%.0f", 1); });
  row("road: ring offset std / scatter in a ring (cm)", [&](const SurfaceStats& s) {
    return fmt("%.2f", 100 * s.ring_offset_std) + " / " + fmt("%.2f", 100 * s.ring_scatter) + " (" +
           std::to_string(s.road_rings) + " rings)";
  });
  row("road: per-laser height offset (cm)", [&](const SurfaceStats& s) { return fmt("%.2f", 100 * s.per_laser_offset_std); });
  row("azimuth step (deg)", [&](const SurfaceStats& s) { return fmt("%.3f", s.azimuth_step_deg); });
  row("gaps of 1 / 2-5 / > 5 columns (per 1000 returns)", [&](const SurfaceStats& s) {
    return fmt("%.1f", 1000 * s.single_gaps) + " / " + fmt("%.1f", 1000 * s.short_gaps) + " / " +
           fmt("%.1f", 1000 * s.long_gaps);
  });
  row("depth edges per 1000 returns / mixed-pixel share", [&](const SurfaceStats& s) {
    return fmt("%.1f", 1000 * s.depth_edges) + " / " + fmt("%.1f %%", 100 * s.mixed_pixel_share);
  });
  row("returns closer than 4 m", [&](const SurfaceStats& s) { return fmt("%.2f %%", 100 * s.near_share); });
  return out;
}

}  // namespace sp
