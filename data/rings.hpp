#pragma once
// Ring (laser) index of each point of a KITTI-ordered scan.
//
// KITTI stores an HDL-64E sweep ring by ring, each ring in increasing azimuth starting near the forward
// direction, so a new ring begins wherever the azimuth steps backwards. This is more robust than A-LOAM's vertical-angle formula
// (../shared/reference/aloam.md, section 1), which mislabels rings on real calibrations.
#include <string>
#include <vector>

#include "common/point_cloud.hpp"

namespace sp {

struct RingSplit {
  std::vector<int> ring_of_point;  // same size as the cloud
  int ring_count = 0;
};

RingSplit split_rings_by_azimuth(const PointCloud& cloud);

// Throws sp::Error ("WHO: a ring split of N points for a scan of M") unless `rings` has one ring a point of
// `cloud`: a split handed on with a scan (features, key-points) must be that scan's.
void require_split_of(const RingSplit& rings, const PointCloud& cloud, const char* who);

}  // namespace sp
