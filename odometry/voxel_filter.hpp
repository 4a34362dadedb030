#pragma once
// Voxel-grid downsampling: one point a voxel, the centroid of the points inside (as PCL's VoxelGrid, which
// A-LOAM uses for its less-flat clouds and map cubes, ../shared/reference/aloam.md sections 1 and 3).
#include "common/point_cloud.hpp"

namespace sp {

// Voxels are the cells floor(p / leaf); the output is ordered by voxel key (deterministic). leaf <= 0
// returns the input unchanged.
PointCloud voxel_downsample(const PointCloud& cloud, double leaf);

}  // namespace sp
