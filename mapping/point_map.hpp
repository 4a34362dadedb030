#pragma once
// The run's map as a user takes it home (sp_odom --save-map, the Python API's Odometry.map()): every point
// the scan-to-map refinement put into its map, in the world frame of the refined poses, one point a voxel.
// Unlike the cube map that the refinement searches (mapping/cube_map.hpp), it follows no sensor and evicts
// nothing: it holds the whole drive.
#include <cstddef>
#include <cstdint>
#include <unordered_set>

#include "common/point_cloud.hpp"
#include "common/pose.hpp"

namespace sp {

class PointMap {
 public:
  // leaf: the voxel side (m). As the cube map's voxel_update "first", a voxel keeps the first point that
  // reaches it: a map point never moves, so the saved map shows each surface as the first pose saw it.
  // Throws sp::Error for leaf <= 0.
  explicit PointMap(double leaf);

  // Adds `points` (in the scan's frame) seen from pose T_w_scan.
  void insert(const PointCloud& points, const Pose& T_w_scan);

  const PointCloud& points() const { return points_; }
  std::size_t size() const { return points_.size(); }
  double leaf() const { return leaf_; }

 private:
  double leaf_, inv_leaf_;
  PointCloud points_;
  std::unordered_set<std::uint64_t> voxels_;
};

}  // namespace sp
