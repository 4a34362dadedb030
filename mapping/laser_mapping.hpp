#pragma once
// A-LOAM scan-to-map refinement (laserMapping, ../shared/reference/aloam.md section 3): the odometry pose
// corrected by T_wmap_wodom, refined against the cube map's edge and plane points, then the scan is added
// to the map. Every frame is mapped, in order (no frame dropping as in ROS).
#include <cstddef>

#include "common/config.hpp"
#include "common/pose.hpp"
#include "mapping/cube_map.hpp"
#include "odometry/feature_extraction.hpp"
#include "odometry/kdtree.hpp"
#include "odometry/pose_problem.hpp"

namespace sp {

struct MappingConfig {
  static constexpr int kMaxNeighbours = 64;  // bound of `neighbours` (stack buffers of the searches)
  double line_leaf = 0.4;   // m; voxel leaf of the current less-sharp cloud and the map's edge points
  double plane_leaf = 0.8;  // m; A-LOAM's KITTI value; the StickyPillars paper uses 1.0
  int rounds = 2;           // association rounds, each followed by a Ceres solve
  int neighbours = 5;       // map points fitted a line or plane
  double max_neighbour_dist_sq = 1.0;  // m^2; the farthest of the neighbours must be closer
  double edge_eigen_ratio = 3.0;       // a line when the largest eigenvalue > ratio x the middle one
  double edge_half_length = 0.1;       // m; the line residual uses centroid +- this x direction
  double plane_max_deviation = 0.2;    // m; any neighbour farther from the fitted plane rejects it
  int min_map_edges = 10;              // matching only with more map edge points than this
  int min_map_planes = 50;             // ... and more map plane points than this
  SolverConfig solver;
  CubeGridConfig grid;

  template <class V>
  void visit(V& v) {
    v("line_leaf", line_leaf, {0, 10});
    v("plane_leaf", plane_leaf, {0, 10});
    v("rounds", rounds, {1, 100});
    v("neighbours", neighbours, {3, kMaxNeighbours});
    v("max_neighbour_dist_sq", max_neighbour_dist_sq, {0, 1e6});
    v("edge_eigen_ratio", edge_eigen_ratio, {1, 1e6});
    v("edge_half_length", edge_half_length, {1e-3, 100});
    v("plane_max_deviation", plane_max_deviation, {0, 100});
    v("min_map_edges", min_map_edges, {0, 1000000});
    v("min_map_planes", min_map_planes, {0, 1000000});
    v.section("solver", solver);
    v.section("grid", grid);
  }
};

struct MappingResult {
  Pose T_w_curr = Pose::Identity();
  bool matched = false;  // false: the map was too small, the corrected odometry pose is kept
  int edge_matches = 0, plane_matches = 0;
  std::size_t map_edges = 0, map_planes = 0;  // in the matching neighbourhood
};

class LaserMapping {
 public:
  explicit LaserMapping(const MappingConfig& cfg);

  // Refines the scan with odometry pose T_wodom_curr against the map, updates T_wmap_wodom and adds the
  // scan's features to the map.
  MappingResult process(const Features& features, const Pose& T_wodom_curr);

  const Pose& T_wmap_wodom() const { return T_wmap_wodom_; }
  const CubeMap& map() const { return map_; }

 private:
  int add_edges(const PointCloud& corners, const Pose& T_w_curr, PoseProblem& problem) const;
  int add_planes(const PointCloud& surfs, const Pose& T_w_curr, PoseProblem& problem) const;

  MappingConfig cfg_;
  CubeMap map_;
  Pose T_wmap_wodom_ = Pose::Identity();
  PointCloud map_edges_, map_planes_;  // the gathered neighbourhood (buffers kept between frames)
  KdTree edge_tree_, plane_tree_;
};

}  // namespace sp
