#pragma once
// Rigid poses as Eigen::Isometry3d plus the KITTI 3x4 row-major text form.
#include <Eigen/Geometry>
#include <array>
#include <string>

#include "common/point_cloud.hpp"

namespace sp {

using Pose = Eigen::Isometry3d;

// Builds a pose from 12 row-major numbers [R | t]. Does not check rigidity (see is_rigid).
Pose pose_from_row_major(const std::array<double, 12>& v);
std::array<double, 12> pose_to_row_major(const Pose& T);

// True when R is orthonormal with det +1 within `tol` (max abs entry of R^T R - I) and all entries finite.
bool is_rigid(const Eigen::Matrix3d& R, double tol = 1e-3);

// Projects a nearly-rotation matrix onto SO(3) (SVD), e.g. after parsing 6-digit KITTI files.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M);

// Geodesic rotation angle in radians of R (acos((trace - 1) / 2), clamped).
double rotation_angle(const Eigen::Matrix3d& R);

// How far apart two poses are: translation distance and the rotation angle between them.
struct PoseGap {
  double metres = 0, degrees = 0;
  bool exceeds(double max_metres, double max_degrees) const { return metres > max_metres || degrees > max_degrees; }
};
PoseGap pose_gap(const Pose& A, const Pose& B);

// The points of `cloud` mapped by T (in double: coordinates kilometres from the origin keep their
// millimetres), each keeping its intensity.
PointCloud transformed(const PointCloud& cloud, const Pose& T);

// "r00 r01 r02 tx r10 ... tz" with %e precision as in the KITTI devkit files.
std::string format_kitti_pose(const Pose& T);

}  // namespace sp
