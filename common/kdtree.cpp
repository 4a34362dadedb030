#include "common/kdtree.hpp"

#include <nanoflann.hpp>
#include <cmath>
#include <limits>
#include <vector>

namespace sp {

struct KdTree::Impl {
  // nanoflann's dataset adaptor over our own copy of the coordinates.
  struct Points {
    std::vector<Eigen::Vector3f> xyz;
    std::size_t kdtree_get_point_count() const { return xyz.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return xyz[i][Eigen::Index(dim)]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const { return false; }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Points, float, std::size_t>,
                                                    Points, 3, std::size_t>;
  static constexpr std::size_t kLeafMaxSize = 20;  // points a leaf: builds ~10% faster than the default 10

  Points points;
  std::unique_ptr<Index> index;
};

KdTree::KdTree() : impl_(std::make_unique<Impl>()) {}
KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

void KdTree::build(const PointCloud& cloud) {
  impl_->points.xyz.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) impl_->points.xyz[i] = cloud[i].xyz();
  build_index();
}

void KdTree::build(const Eigen::Matrix3Xf& points) {
  impl_->points.xyz.resize(std::size_t(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) impl_->points.xyz[std::size_t(i)] = points.col(i);
  build_index();
}

void KdTree::build_index() {
  impl_->index.reset();
  if (impl_->points.xyz.empty()) return;
  impl_->index = std::make_unique<Impl::Index>(3, impl_->points,
                                               nanoflann::KDTreeSingleIndexAdaptorParams(Impl::kLeafMaxSize));
  impl_->index->buildIndex();
}

std::size_t KdTree::size() const { return impl_->points.xyz.size(); }

std::size_t KdTree::knn(const Eigen::Vector3f& q, std::size_t k, std::size_t* indices,
                        float* squared_distances) const {
  if (!impl_->index || k == 0) return 0;
  return impl_->index->knnSearch(q.data(), k, indices, squared_distances);
}

std::size_t KdTree::knn_within(const Eigen::Vector3f& q, std::size_t k, double max_squared_distance,
                               std::size_t* indices, float* squared_distances) const {
  if (!impl_->index || k == 0) return 0;
  // The smallest float not below the bound: for a float distance d, d < bound exactly when d < the double.
  float bound = float(max_squared_distance);
  if (double(bound) < max_squared_distance) bound = std::nextafter(bound, std::numeric_limits<float>::infinity());
  // nanoflann's k-NN result set reads its worst distance from the last slot, which init() sets to the
  // largest float: set to the bound instead, points at or beyond it are never added and branches beyond it
  // never searched. The slot is overwritten only when the k-th point is found, closer than the bound.
  nanoflann::KNNResultSet<float, std::size_t, std::size_t> result(k);
  result.init(indices, squared_distances);
  squared_distances[k - 1] = bound;
  impl_->index->findNeighbors(result, q.data(), nanoflann::SearchParams());
  return result.size();
}

}  // namespace sp
