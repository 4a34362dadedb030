#include "data/rings.hpp"

#include <cmath>

namespace sp {

RingSplit split_rings_by_azimuth(const PointCloud& cloud) {
  RingSplit out;
  out.ring_of_point.resize(cloud.size());
  if (cloud.empty()) return out;
  // Within a ring the azimuth only grows (0 .. 2 pi); a step back by more than kBackStep starts the next
  // ring, unless the current ring has too few points to be one (a ring may begin just below 2 pi).
  constexpr double kBackStep = 10.0 * M_PI / 180.0;
  constexpr int kMinRingPoints = 8;
  int ring = 0, in_ring = 0;
  double prev = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    double az = std::atan2(double(cloud[i].y), double(cloud[i].x));
    if (az < 0) az += 2.0 * M_PI;
    if (i > 0 && az < prev - kBackStep && in_ring >= kMinRingPoints) {
      ++ring;
      in_ring = 0;
    }
    prev = az;
    ++in_ring;
    out.ring_of_point[i] = ring;
  }
  out.ring_count = ring + 1;
  return out;
}

}  // namespace sp
