#include "mapping/point_map.hpp"

#include <string>

#include "common/error.hpp"
#include "odometry/voxel_filter.hpp"

namespace sp {

PointMap::PointMap(double leaf) : leaf_(leaf), inv_leaf_(leaf > 0 ? 1.0 / leaf : 0.0) {
  if (!(leaf > 0)) throw Error("map leaf " + std::to_string(leaf) + " m: must be > 0");
}

void PointMap::insert(const PointCloud& points, const Pose& T_w_scan) {
  for (const PointXYZI& q : transformed(points, T_w_scan))
    if (voxels_.insert(voxel_key(q, inv_leaf_)).second) points_.push_back(q);
}

}  // namespace sp
