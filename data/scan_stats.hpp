#pragma once
// Statistics of one scan, for the simulator's realism report (simulated vs real KITTI side by side).
#include <string>
#include <vector>

#include "common/point_cloud.hpp"

namespace sp {

struct ScanStats {
  std::size_t points = 0;
  int rings = 0;
  double ring_points_min = 0, ring_points_median = 0, ring_points_max = 0;
  double range_min = 0, range_median = 0, range_max = 0;
  std::vector<double> range_hist;       // fraction of points per 10 m bin, last bin >= 70 m
  std::vector<double> reflectance_hist; // fraction per 0.1 bin in [0, 1]
  double reflectance_mean = 0;
  double ground_fraction = 0;           // points more than `ground_z` below the sensor
};

// ground_z: points with z < ground_z count as ground (KITTI's sensor is 1.73 m above the road).
ScanStats compute_scan_stats(const PointCloud& cloud, double ground_z = -1.5);

// Markdown table with one column per named scan.
std::string format_scan_stats(const std::vector<std::string>& names, const std::vector<ScanStats>& stats);

}  // namespace sp
