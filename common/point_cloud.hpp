#pragma once
// The point type of the whole product: KITTI's on-disk layout (float32 x y z reflectance, 16 bytes).
#include <Eigen/Core>
#include <vector>

namespace sp {

struct PointXYZI {
  float x = 0.f, y = 0.f, z = 0.f, intensity = 0.f;

  Eigen::Vector3f xyz() const { return {x, y, z}; }
  Eigen::Vector3d xyzd() const { return {double(x), double(y), double(z)}; }
};
static_assert(sizeof(PointXYZI) == 16, "PointXYZI must match KITTI's 16-byte point");

using PointCloud = std::vector<PointXYZI>;

}  // namespace sp
