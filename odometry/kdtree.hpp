#pragma once
// A 3-D kd-tree over a point cloud for the nearest-neighbour searches of odometry and mapping
// (nanoflann behind a small interface, so that its header stays in kdtree.cpp).
#include <Eigen/Core>
#include <cstddef>
#include <memory>

#include "common/point_cloud.hpp"

namespace sp {

class KdTree {
 public:
  KdTree();
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  // Copies the coordinates of `cloud` and builds the index (an empty cloud gives an empty tree).
  void build(const PointCloud& cloud);
  std::size_t size() const;

  // The k nearest points of q, closest first: their indices into the built cloud and squared distances.
  // Returns how many were found (fewer than k only when the tree holds fewer points).
  std::size_t knn(const Eigen::Vector3f& q, std::size_t k, std::size_t* indices, float* squared_distances) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sp
