#pragma once
// A-LOAM's map (laserMapping, ../shared/reference/aloam.md section 3): a fixed grid of cubes (21 x 21 x 11
// of 50 m) that follows the sensor by shifting whole slices, each cube holding voxel-filtered edge and plane
// points. Its size bounds the memory: shifted-out slices are cleared.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "common/config.hpp"
#include "common/point_cloud.hpp"

namespace sp {

struct CubeGridConfig {
  double cube_size = 50.0;                  // m
  std::array<int, 3> dims{21, 21, 11};      // cubes along x, y, z
  std::array<int, 3> initial_centre{10, 10, 5};  // grid cube of the world origin
  int shift_margin = 3;                     // shift when the sensor is within 3 cubes of a border
  std::array<int, 3> search_half{2, 2, 1};  // matching neighbourhood: 5 x 5 x 3 cubes

  template <class V>
  void visit(V& v) {
    v("cube_size", cube_size, {1, 10000});
    v("width", dims[0], {1, 1000});
    v("height", dims[1], {1, 1000});
    v("depth", dims[2], {1, 1000});
    v("centre_width", initial_centre[0], {0, 1000});
    v("centre_height", initial_centre[1], {0, 1000});
    v("centre_depth", initial_centre[2], {0, 1000});
    v("shift_margin", shift_margin, {0, 500});
    v("search_half_width", search_half[0], {0, 500});
    v("search_half_height", search_half[1], {0, 500});
    v("search_half_depth", search_half[2], {0, 500});
  }
};

class CubeMap {
 public:
  // Throws sp::Error when the grid is inconsistent (centre outside, margin or neighbourhood too large).
  explicit CubeMap(const CubeGridConfig& cfg);

  // Shifts the grid (clearing the slices that fall off) until the sensor's cube is at least shift_margin
  // cubes from every border.
  void recentre(const Eigen::Vector3d& sensor_position);

  // The edge and plane points of the search neighbourhood around the sensor's cube.
  void gather(const Eigen::Vector3d& sensor_position, PointCloud& edges, PointCloud& planes) const;

  // Adds world-frame points to their cubes (points outside the grid are dropped) and re-filters each
  // cube that received points with the given voxel leaves.
  void insert(const PointCloud& edges, const PointCloud& planes, double edge_leaf, double plane_leaf);

  std::size_t edge_points() const;
  std::size_t plane_points() const;
  std::size_t shifts() const { return shifts_; }

 private:
  struct Cube {
    PointCloud edges, planes;
  };
  std::array<int, 3> grid_index(const Eigen::Vector3d& p) const;  // may lie outside the grid
  bool inside(const std::array<int, 3>& g) const;
  std::size_t flat(const std::array<int, 3>& g) const;
  void shift(int axis, int direction);

  CubeGridConfig cfg_;
  std::array<int, 3> centre_;  // grid index of the world cube holding the origin (A-LOAM's laserCloudCen*)
  std::vector<Cube> cubes_;
  std::size_t shifts_ = 0;
};

}  // namespace sp
