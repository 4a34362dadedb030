#pragma once
// Nearest-point queries restricted to one ring of a ring-ordered feature cloud (intensity = ring index,
// as extract_features writes it). A-LOAM (../shared/reference/aloam.md section 2) finds the second and
// third correspondence points by scanning the cloud outwards over the rings within +-2.5 of the first one;
// the nearest point of each of those rings is the same choice. Each ring is kept sorted by azimuth, and a
// query scans outwards from the query's azimuth until the angular bound |x - p| >= rho_x sin|d_azimuth|
// (rho_x: horizontal range of x) rules out every farther point: exact, and a few points a query instead
// of a few thousand.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "common/point_cloud.hpp"

namespace sp {

class RingIndex {
 public:
  // `cloud` must be ordered by ring (non-decreasing intensity); its coordinates are copied.
  void build(const PointCloud& cloud);

  struct Hit {
    std::size_t index = 0;  // into the built cloud
    double squared_distance = 0;
    bool found = false;
  };
  // The nearest point of `ring` to x closer than sqrt(max_squared_distance), other than the cloud index
  // `exclude` (pass size() to exclude none).
  Hit nearest(int ring, const Eigen::Vector3d& x, double max_squared_distance, std::size_t exclude) const;
  std::size_t size() const { return size_; }

 private:
  struct Entry {
    double azimuth;
    std::size_t index;
    Eigen::Vector3d p;
  };
  std::size_t size_ = 0;
  std::vector<std::vector<Entry>> rings_;  // per ring, sorted by azimuth in [-pi, pi)
};

}  // namespace sp
