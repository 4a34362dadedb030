#include "data/elevation_correction.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace sp {

void correct_elevation(PointCloud& cloud, double degrees) {
  if (degrees == 0.0) return;
  const double angle = degrees * M_PI / 180.0;
  for (PointXYZI& point : cloud) {
    const Eigen::Vector3d p = point.xyzd();
    const Eigen::Vector3d axis = p.cross(Eigen::Vector3d::UnitZ());
    const double norm = axis.norm();
    if (!(norm > 0.0)) continue;
    const Eigen::Vector3d q = Eigen::AngleAxisd(angle, axis / norm) * p;
    point.x = float(q.x()), point.y = float(q.y()), point.z = float(q.z());
  }
}

}  // namespace sp
