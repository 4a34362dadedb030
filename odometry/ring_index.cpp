#include "odometry/ring_index.hpp"

#include <algorithm>
#include <cmath>

namespace sp {

void RingIndex::build(const PointCloud& cloud) {
  size_ = cloud.size();
  const int rings = cloud.empty() ? 0 : int(cloud.back().intensity) + 1;
  rings_.assign(std::size_t(rings), {});
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int r = int(cloud[i].intensity);
    if (r >= 0 && r < rings) rings_[std::size_t(r)].push_back({std::atan2(double(cloud[i].y), double(cloud[i].x)), i, cloud[i].xyzd()});
  }
  for (auto& ring : rings_)
    std::sort(ring.begin(), ring.end(), [](const Entry& a, const Entry& b) { return a.azimuth < b.azimuth; });
}

RingIndex::Hit RingIndex::nearest(int ring, const Eigen::Vector3d& x, double max_squared_distance,
                                  std::size_t exclude) const {
  Hit best;
  best.squared_distance = max_squared_distance;
  if (ring < 0 || ring >= int(rings_.size()) || rings_[std::size_t(ring)].empty()) return best;
  const std::vector<Entry>& entries = rings_[std::size_t(ring)];
  const double azimuth = std::atan2(x.y(), x.x());
  const double rho = std::hypot(x.x(), x.y());
  const long n = long(entries.size());
  const long start = long(std::lower_bound(entries.begin(), entries.end(), azimuth,
                                           [](const Entry& e, double a) { return e.azimuth < a; }) -
                          entries.begin());
  // Walks one way round the ring (wrapping) until the angular bound exceeds the best distance so far.
  auto walk = [&](long first, long step) {
    for (long k = 0; k < n; ++k) {
      const Entry& e = entries[std::size_t(((first + step * k) % n + n) % n)];
      const double d_azimuth = std::abs(std::remainder(e.azimuth - azimuth, 2.0 * M_PI));
      if (d_azimuth >= M_PI_2) break;  // the bound holds up to a quarter turn; farther points are behind
      const double bound = rho * std::sin(d_azimuth);
      if (bound * bound >= best.squared_distance) break;
      if (e.index == exclude) continue;
      const double d2 = (e.p - x).squaredNorm();
      if (d2 < best.squared_distance) best = {e.index, d2, true};
    }
  };
  walk(start, +1);
  walk(start - 1, -1);
  return best;
}

}  // namespace sp
