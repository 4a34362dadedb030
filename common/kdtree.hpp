#pragma once
// The 3-D k-d tree of the project: nearest-neighbour searches of odometry, mapping, key-point statistics and
// the tests (nanoflann behind a small interface, so that its header stays in kdtree.cpp). The simulator's
// 2-D road index (simulator/road_network.hpp) is the one other nanoflann user: a radius search over road
// segments.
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
  // The same over the columns of a 3 x N matrix.
  void build(const Eigen::Matrix3Xf& points);
  std::size_t size() const;

  // The k nearest points of q, closest first: their indices into the built cloud and squared distances.
  // Returns how many were found (fewer than k only when the tree holds fewer points).
  std::size_t knn(const Eigen::Vector3f& q, std::size_t k, std::size_t* indices, float* squared_distances) const;
  // The same among the points closer than sqrt(max_squared_distance) (fewer than k when fewer are): the
  // search prunes every branch beyond the bound, so a query far from the points (a scan point the map does
  // not cover) costs a few nodes instead of a walk to the k nearest, however far they are.
  std::size_t knn_within(const Eigen::Vector3f& q, std::size_t k, double max_squared_distance, std::size_t* indices,
                         float* squared_distances) const;

 private:
  void build_index();

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sp
