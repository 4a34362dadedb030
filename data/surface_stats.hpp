#pragma once
// The statistics of one scan that decide registration, for the realism report (issue [realism] item 0 b):
// how rough surfaces are against local planes spanning several rings, how much of the scene has no surface
// at all (foliage, clutter), how far the rings sit from each other on the road, how many returns are
// missing inside a ring, how often a beam splits between a foreground and a background (mixed pixels), and
// how many returns come from closer than the ground ring. Each is computed the same way on real and
// simulated scans, so a difference between the columns is a difference of the scans.
#include <array>
#include <string>
#include <vector>

#include "common/point_cloud.hpp"

namespace sp {

struct SurfaceStatsConfig {
  // Local neighbourhoods: the points within max(min_radius, radius_per_metre x range) of a query, at least
  // min_neighbours of them from at least min_rings rings; the radius grows with range as the ring spacing
  // does (1/3 to 1/2 deg), so a neighbourhood spans about five rings at every range.
  double radius_per_metre = 0.025;
  double min_radius = 0.15;
  int min_neighbours = 10;
  int min_rings = 3;
  int max_neighbours = 64;
  int query_stride = 4;  // every n-th point is a query (all points stay neighbours)
  // Road patch for the ring offsets: the lane ahead and behind the car, where every ring crosses flat
  // asphalt; a point counts once it lies within inlier_band of the robust plane.
  double road_half_width = 2.5;
  double road_near = 4.0, road_far = 20.0;
  double road_z_max = -1.3;   // below the sensor (KITTI's sensor is 1.73 m above the road)
  double inlier_band = 0.10;
  int min_ring_inliers = 30;
  // Mixed pixels: a depth edge is a jump of more than edge_jump between a point's ring neighbours one
  // column apart; the middle point is mixed when it lies inside the middle half of the jump.
  double edge_jump = 1.0;
  double near_range = 4.0;    // returns closer than this (the ground ring starts at ~4-5 m)
};

struct SurfaceStats {
  static constexpr int kRangeBins = 4;  // 0-10, 10-20, 20-40, >= 40 m
  static const std::array<const char*, kRangeBins> kRangeBinNames;
  // Per range bin over the query points with a neighbourhood: the median of the plane residual (the
  // smallest principal standard deviation) over the planar ones, and the share of each dimensionality
  // label (Demantke et al. 2011: linear, planar, scattered, whichever of (s1-s2)/s1, (s2-s3)/s1, s3/s1 is
  // largest, s the principal standard deviations).
  std::array<double, kRangeBins> plane_residual_median{};
  std::array<double, kRangeBins> planar_share{}, linear_share{}, scattered_share{};
  std::array<double, kRangeBins> queries{};  // query points with a neighbourhood, per bin
  // The planar neighbourhoods' residual median at kIncidenceNear-kIncidenceFar by the beam's incidence on
  // the plane (|cos| of the ray against the normal: facing >= 0.7, oblique 0.3-0.7, grazing < 0.3), and
  // how many there are: a residual that grows with range alone is the sensor's noise, one that grows
  // towards grazing the beam's footprint, one that is alike at every incidence the surfaces themselves.
  static constexpr int kIncidenceBins = 3;
  static constexpr double kIncidenceNear = 10.0, kIncidenceFar = 40.0;
  std::array<double, kIncidenceBins> residual_by_incidence{}, incidence_planes{};
  // Ground: the standard deviation across rings of each ring's median height over the road plane, and the
  // median over rings of the spread within a ring (1.4826 x the median absolute deviation).
  double ring_offset_std = 0, ring_scatter = 0;
  // The part of the offsets fixed per laser, from their second difference across neighbouring rings
  // (the road's shape cancels there; the std of all offsets above also holds its grade and dips).
  double per_laser_offset_std = 0;
  int road_rings = 0;
  // Missing returns: one column missing between two returns of a ring (the signature of a lost return on
  // a surface), 2-5 columns, and longer gaps (sky, nothing in range), per return; the column step is the
  // median azimuth step.
  double single_gaps = 0, short_gaps = 0, long_gaps = 0;
  double azimuth_step_deg = 0;
  // Depth edges per return, and the share of them with a mixed pixel.
  double depth_edges = 0, mixed_pixel_share = 0;
  double near_share = 0;  // returns closer than near_range
};

SurfaceStats compute_surface_stats(const PointCloud& cloud, const SurfaceStatsConfig& cfg = {});

// Markdown rows (no header) with one column per scan, to follow format_scan_stats' table.
std::string format_surface_stats(const std::vector<SurfaceStats>& stats);

}  // namespace sp
