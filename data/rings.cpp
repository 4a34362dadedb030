#include "data/rings.hpp"

#include <cmath>

namespace sp {

RingSplit split_rings_by_azimuth(const PointCloud& cloud) {
  RingSplit out;
  out.ring_of_point.resize(cloud.size());
  if (cloud.empty()) return out;
  constexpr double kTwoPi = 2.0 * M_PI;
  int ring = 0;
  bool seen_rear = false;  // the ring has passed azimuth (pi/2, 3pi/2)
  double prev = -1.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    double az = std::atan2(double(cloud[i].y), double(cloud[i].x));
    if (az < 0) az += kTwoPi;
    if (az > M_PI_2 && az < 3.0 * M_PI_2) seen_rear = true;
    if (seen_rear && prev > 3.0 * M_PI_2 && az < M_PI_2) {
      ++ring;
      seen_rear = false;
    }
    prev = az;
    out.ring_of_point[i] = ring;
  }
  out.ring_count = ring + 1;
  return out;
}

}  // namespace sp
