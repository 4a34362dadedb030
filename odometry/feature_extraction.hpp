#pragma once
// A-LOAM scan registration (../shared/reference/aloam.md, section 1): rings, curvature, sectors, and the
// sharp / less-sharp / flat / less-flat feature clouds that odometry and mapping match.
#include <cstddef>
#include <string>
#include <vector>

#include "common/config.hpp"
#include "common/point_cloud.hpp"
#include "common/work_share.hpp"
#include "data/rings.hpp"

namespace sp {

// A-LOAM's vertical-angle ring formula for the HDL-64E (section 1), kept as an alternative to the
// azimuth-wrap ring split: upper block ring = int((top - a) * upper_rings_per_deg + 0.5), lower block
// ring = upper_rings + int((block_split - a) * lower_rings_per_deg + 0.5).
struct VerticalAngleRings {
  double top_deg = 2.0;
  double block_split_deg = -8.83;
  double bottom_deg = -24.33;
  double upper_rings_per_deg = 3.0;
  double lower_rings_per_deg = 2.0;
  int upper_rings = 32;

  template <class V>
  void visit(V& v) {
    v("top_deg", top_deg, {-90, 90});
    v("block_split_deg", block_split_deg, {-90, 90});
    v("bottom_deg", bottom_deg, {-90, 90});
    v("upper_rings_per_deg", upper_rings_per_deg, {0.01, 100});
    v("lower_rings_per_deg", lower_rings_per_deg, {0.01, 100});
    v("upper_rings", upper_rings, {0, 1000});
  }
};

// Every number of scan registration, with A-LOAM's KITTI (HDL-64E launch file) values.
struct FeatureConfig {
  double minimum_range = 5.0;        // m; KITTI launch value (the code default is 0.1)
  // m; not in A-LOAM: beyond any automotive LiDAR's reach (HDL-64E: 120 m), so finite but corrupt
  // coordinates (1e30 m) never reach the solvers, where they swamped the normal equations of the
  // degeneracy test (docs/reliability.md).
  double maximum_range = 1000.0;
  std::string ring_method = "azimuth";  // "azimuth": KITTI's ring-by-ring storage (data/rings.hpp);
                                        // "vertical_angle": A-LOAM's formula (VerticalAngleRings)
  int max_ring = 50;                 // A-LOAM uses rings 0..50 of the 64 (the lowest see mostly the car)
  int curvature_half_window = 5;     // c over the 5 neighbours on each side (10 in all)
  int sectors = 6;                   // equal index sectors a ring
  int sharp_per_sector = 2;
  int less_sharp_per_sector = 20;    // includes the sharp ones
  int flat_per_sector = 4;
  double curvature_threshold = 0.1;  // sharp / less-sharp: c > t; flat: c < t
  int suppression_half_window = 5;   // neighbours marked picked on each side of a pick
  double suppression_gap_sq = 0.05;  // m^2; suppression stops at the first larger neighbour gap
  double less_flat_leaf = 0.2;       // m; voxel leaf of the less-flat cloud, per ring
  VerticalAngleRings vertical_angle;

  template <class V>
  void visit(V& v) {
    v("minimum_range", minimum_range, {0, 100});
    v("maximum_range", maximum_range, {0, 1e9});
    v("ring_method", ring_method);
    v("max_ring", max_ring, {0, 1000});
    v("curvature_half_window", curvature_half_window, {1, 50});
    v("sectors", sectors, {1, 100});
    v("sharp_per_sector", sharp_per_sector, {0, 1000});
    v("less_sharp_per_sector", less_sharp_per_sector, {0, 10000});
    v("flat_per_sector", flat_per_sector, {0, 1000});
    v("curvature_threshold", curvature_threshold, {0, 1e6});
    v("suppression_half_window", suppression_half_window, {0, 50});
    v("suppression_gap_sq", suppression_gap_sq, {0, 100});
    v("less_flat_leaf", less_flat_leaf, {0, 10});
    v.section("vertical_angle", vertical_angle);
  }
};

// The feature clouds of one scan, each ordered ring by ring. As in A-LOAM, each point's intensity holds
// its ring index (the odometry's +-2.5 ring rule reads it back), not the reflectance. A-LOAM adds
// 0.1 x the relative sweep time, which only its undistortion reads; that is off on KITTI, so it is omitted.
struct Features {
  PointCloud sharp, less_sharp, flat, less_flat;
  std::size_t input_points = 0;  // points in the scan
  std::size_t used_points = 0;   // after the range and ring filters
};

// Throws sp::Error when the config cannot work (an unknown ring_method), so that runs fail before output.
void validate(const FeatureConfig& cfg);

// Throws sp::Error on an unknown ring_method. Any cloud (also an empty one) is accepted.
Features extract_features(const PointCloud& cloud, const FeatureConfig& cfg);
// The same with the scan's rings split already (used by ring_method azimuth; vertical_angle assigns its own).
// With `share`, the rings' selections run as its loop (WorkShare::run): the same features on any thread.
Features extract_features(const PointCloud& cloud, const RingSplit& rings, const FeatureConfig& cfg,
                          WorkShare* share = nullptr);

// Per-point ring index by `cfg.ring_method`; -1 for points the method rejects (outside its angle range).
std::vector<int> assign_rings(const PointCloud& cloud, const FeatureConfig& cfg);

}  // namespace sp
