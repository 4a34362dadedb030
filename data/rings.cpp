#include "data/rings.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/error.hpp"

namespace sp {

namespace {

// atan2 in [0, 2 pi) without the libm call, which was a third of key-point selection: the polynomial of
// Abramowitz & Stegun 4.4.49 on [0, 1] (error < 2e-8 rad, far below the 10 deg step that splits rings),
// branch-free so the loop over a scan vectorises.
double azimuth(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);
  const double t = hi > 0 ? lo / hi : 0.0, t2 = t * t;
  double a = 0.0028662257;
  for (double c : {-0.0161657367, 0.0429096138, -0.0752896400, 0.1065626393, -0.1420889944, 0.1999355085,
                   -0.3333314528, 1.0})
    a = a * t2 + c;
  a *= t;                                  // atan(lo / hi) in [0, pi / 4]
  a = ay > ax ? M_PI / 2 - a : a;          // first octant -> first quadrant
  a = x < 0 ? M_PI - a : a;                // -> upper half plane
  a = y < 0 ? 2 * M_PI - a : a;            // -> [0, 2 pi)
  return a >= 2 * M_PI ? 0.0 : a;
}

}  // namespace

RingSplit split_rings_by_azimuth(const PointCloud& cloud) {
  RingSplit out;
  out.ring_of_point.resize(cloud.size());
  if (cloud.empty()) return out;
  // Within a ring the azimuth only grows (0 .. 2 pi); a step back by more than kBackStep starts the next
  // ring, unless the current ring has too few points to be one (a ring may begin just below 2 pi).
  constexpr double kBackStep = 10.0 * M_PI / 180.0;
  constexpr int kMinRingPoints = 8;
  std::vector<double> az_of(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) az_of[i] = azimuth(cloud[i].y, cloud[i].x);
  int ring = 0, in_ring = 0;
  double prev = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double az = az_of[i];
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

void require_split_of(const RingSplit& rings, const PointCloud& cloud, const char* who) {
  if (rings.ring_of_point.size() != cloud.size())
    throw Error(std::string(who) + ": a ring split of " + std::to_string(rings.ring_of_point.size()) +
                " points for a scan of " + std::to_string(cloud.size()));
}

}  // namespace sp
