#pragma once
// A-LOAM's map (laserMapping, ../shared/reference/aloam.md section 3): a fixed grid of cubes (21 x 21 x 11
// of 50 m) that follows the sensor by shifting whole slices, each cube holding voxel-filtered edge and plane
// points. Its size bounds the memory: shifted-out slices are cleared. Beyond A-LOAM, which copies the
// neighbourhood and builds two k-d trees over it every frame, each cube keeps its points in cells updated as
// points arrive (mapping/cell_table.hpp), and the nearest-neighbour searches run on those cells.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include "common/config.hpp"
#include "common/point_cloud.hpp"
#include "mapping/cell_table.hpp"

namespace sp {

struct CubeGridConfig {
  double cube_size = 50.0;                  // m
  std::array<int, 3> dims{21, 21, 11};      // cubes along x, y, z
  std::array<int, 3> initial_centre{10, 10, 5};  // grid cube of the world origin
  int shift_margin = 3;                     // shift when the sensor is within 3 cubes of a border
  std::array<int, 3> search_half{2, 2, 1};  // matching neighbourhood: 5 x 5 x 3 cubes
  // Bound of the map's points (edges + planes), beyond A-LOAM, whose memory grows with the area driven:
  // beyond it the cubes farthest from the sensor are emptied first, never the matching neighbourhood; a
  // revisit after more road than it holds finds no map. 0: no bound (A-LOAM). Sizes:
  // docs/mapping_settings.md#max_points.
  int max_points = 500000;
  // How a voxel of the map takes new points (beyond A-LOAM):
  // "first": a new point only where its voxel (edge or plane leaf) holds none yet, and a map point never
  //   moves (KISS-ICP's voxel map), so the map does not follow the latest scans' errors;
  // "centroid": A-LOAM: each cube that received points is voxel-filtered again, a voxel becoming the
  //   centroid of its old point and the new ones.
  std::string voxel_update = "first";
  // Side of the cells of the neighbour search (m). A search within radius r visits the cells that its
  // bounding box overlaps: 2 x 2 x 2 for the fine radius (1 m) at 2 m.
  double cell_size = 2.0;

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
    v("max_points", max_points, {0, 2e9});
    v("voxel_update", voxel_update);
    v("cell_size", cell_size, {0.1, 100});
  }
};

class CubeMap {
 public:
  // Throws sp::Error when the grid is inconsistent (centre outside, margin or neighbourhood too large) or
  // voxel_update is unknown.
  explicit CubeMap(const CubeGridConfig& cfg);

  // Shifts the grid (clearing the slices that fall off) until the sensor's cube is at least shift_margin
  // cubes from every border.
  void recentre(const Eigen::Vector3d& sensor_position);

  // The edge and plane points of the search neighbourhood around the sensor's cube.
  void gather(const Eigen::Vector3d& sensor_position, PointCloud& edges, PointCloud& planes) const;
  // Sets the search neighbourhood of knn_within to the cubes around the sensor's cube (gather's cubes) and
  // returns how many edge and plane points they hold.
  std::array<std::size_t, 2> select(const Eigen::Vector3d& sensor_position);

  enum class Layer { edges, planes };
  // The k nearest points of q (at most kMaxK) in `layer` of the selected neighbourhood within
  // sqrt(max_squared_distance), closest first; returns how many (fewer than k when fewer are that close).
  // `views` (optional): each point's viewpoint index (viewpoint()).
  static constexpr std::size_t kMaxK = 64;
  std::size_t knn_within(Layer layer, const Eigen::Vector3f& q, std::size_t k, double max_squared_distance,
                         Eigen::Vector3f* points, float* squared_distances, std::uint32_t* views = nullptr) const;

  // Adds world-frame points to their cubes (points outside the grid are dropped) by voxel_update with the
  // given voxel leaves, then enforces max_points around the sensor. The points are seen from
  // sensor_position: with voxel_update "first" each keeps it as its viewpoint.
  void insert(const PointCloud& edges, const PointCloud& planes, double edge_leaf, double plane_leaf,
              const Eigen::Vector3d& sensor_position);

  // The sensor position a map point was seen from, by the index knn_within gives; false for kNoView (the
  // "centroid" map, whose voxels mix the scans).
  static constexpr std::uint32_t kNoView = CellPoints::kNoView;
  bool viewpoint(std::uint32_t view, Eigen::Vector3d& sensor_position) const;

  std::size_t edge_points() const;
  std::size_t plane_points() const;
  std::size_t points() const { return points_; }
  std::size_t shifts() const { return shifts_; }
  std::size_t evicted_cubes() const { return evicted_; }  // emptied to keep max_points

 private:
  using Cells = CellTable;  // the points by search cell
  struct Cube {
    PointCloud edges, planes;
    std::unordered_set<std::uint64_t> edge_voxels, plane_voxels;  // occupied voxels ("first" only)
    Cells edge_cells, plane_cells;                                // the points by search cell
  };
  Eigen::Vector3i cell_of(const Eigen::Vector3f& p) const;  // the search cell of p
  void add_to_cells(const Eigen::Vector3f& p, Cells& cells, std::uint32_t view = kNoView) const;
  void index(Cube& cube) const;  // the cells of all of the cube's points
  std::array<int, 3> grid_index(const Eigen::Vector3d& p) const;  // may lie outside the grid
  bool inside(const std::array<int, 3>& g) const;
  std::size_t flat(const std::array<int, 3>& g) const;
  void shift(int axis, int direction);
  void evict_farthest(const Eigen::Vector3d& sensor_position);

  CubeGridConfig cfg_;
  bool keep_first_;  // voxel_update == "first"
  std::array<int, 3> centre_;  // grid index of the world cube holding the origin (A-LOAM's laserCloudCen*)
  std::array<int, 3> selected_{0, 0, 0};  // grid index of the neighbourhood's centre cube (select())
  std::vector<Cube> cubes_;
  std::size_t shifts_ = 0, evicted_ = 0;
  std::size_t points_ = 0;  // edges + planes held, kept up to date by insert, shift and eviction
  std::vector<Eigen::Vector3f> viewpoints_;  // the sensor position of each insert ("first" only)
};

}  // namespace sp
