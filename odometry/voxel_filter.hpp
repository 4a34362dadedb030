#pragma once
// Voxel-grid downsampling: one point a voxel, the centroid of the points inside (as PCL's VoxelGrid, which
// A-LOAM uses for its less-flat clouds and map cubes, ../shared/reference/aloam.md sections 1 and 3).
#include <cstdint>

#include "common/point_cloud.hpp"

namespace sp {

// Voxels are the cells floor(p / leaf); the output is ordered by voxel key (deterministic). leaf <= 0
// returns the input unchanged.
PointCloud voxel_downsample(const PointCloud& cloud, double leaf);

// The key of p's voxel floor(p * inv_leaf), 21 bits a coordinate (+-2^20 voxels; beyond, it saturates).
std::uint64_t voxel_key(const PointXYZI& p, double inv_leaf);

}  // namespace sp
