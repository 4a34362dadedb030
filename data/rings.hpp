#pragma once
// Ring (laser) index of each point of a KITTI-ordered scan.
//
// KITTI stores an HDL-64E sweep ring by ring, each ring in increasing azimuth starting near the forward
// direction, so a new ring begins wherever the azimuth steps backwards. This is more robust than A-LOAM's vertical-angle formula
// (../shared/reference/aloam.md, section 1), which mislabels rings on real calibrations.
#include <vector>

#include "common/point_cloud.hpp"

namespace sp {

struct RingSplit {
  std::vector<int> ring_of_point;  // same size as the cloud
  int ring_count = 0;
};

RingSplit split_rings_by_azimuth(const PointCloud& cloud);

}  // namespace sp
