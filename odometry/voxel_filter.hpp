#pragma once
// Voxel-grid downsampling: one point a voxel, the centroid of the points inside (as PCL's VoxelGrid, which
// A-LOAM uses for its less-flat clouds and map cubes, ../shared/reference/aloam.md sections 1 and 3).
#include <Eigen/Core>
#include <cstdint>

#include "common/point_cloud.hpp"

namespace sp {

// Voxels are the cells floor(p / leaf); the output is ordered by voxel key (deterministic). leaf <= 0
// returns the input unchanged.
PointCloud voxel_downsample(const PointCloud& cloud, double leaf);

// The voxel floor(p * inv_leaf) of p, each coordinate saturated at +-2^20 (the key range).
Eigen::Vector3i voxel_of(const Eigen::Vector3f& p, double inv_leaf);
// A voxel's key, 21 bits a coordinate (coordinates beyond +-2^20 saturate).
std::uint64_t voxel_key(const Eigen::Vector3i& voxel);
// The key of p's voxel: voxel_key(voxel_of(p, inv_leaf)).
std::uint64_t voxel_key(const PointXYZI& p, double inv_leaf);

}  // namespace sp
