#include "data/elevation_correction.hpp"

#include <cmath>

namespace sp {

void correct_elevation(PointCloud& cloud, double degrees) {
  if (degrees == 0.0) return;
  const double angle = degrees * M_PI / 180.0, c = std::cos(angle), s = std::sin(angle);
  // Rodrigues' rotation about a = (y, -x, 0) / h, h the horizontal range, in closed form: a . p = 0 and
  // a x p = (-x z / h, -y z / h, h), so p' = (x (c - s z / h), y (c - s z / h), z c + h s): the point's
  // elevation grows by the angle, its azimuth stays. One sine and cosine a scan, not one a point.
  for (PointXYZI& p : cloud) {
    const double x = p.x, y = p.y, z = p.z, h = std::sqrt(x * x + y * y);
    if (!(h > 0.0)) continue;
    const double k = c - s * z / h;
    p.x = float(x * k), p.y = float(y * k), p.z = float(z * c + h * s);
  }
}

}  // namespace sp
