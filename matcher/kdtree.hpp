#pragma once
// nanoflann (1.4.3 API) over a column-major Eigen matrix: one column a point, `Dim` rows.
#include <Eigen/Core>
#include <nanoflann.hpp>

namespace sp {

template <int Dim>
struct ColumnPointsAdaptor {
  const Eigen::Matrix<float, Dim, Eigen::Dynamic>* points = nullptr;
  std::size_t kdtree_get_point_count() const { return std::size_t(points->cols()); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)(Eigen::Index(d), Eigen::Index(i)); }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};

template <int Dim>
using ColumnKdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, ColumnPointsAdaptor<Dim>>,
                                                         ColumnPointsAdaptor<Dim>, Dim, std::size_t>;

}  // namespace sp
