#include "common/pose.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>

namespace sp {

Pose pose_from_row_major(const std::array<double, 12>& v) {
  Pose T = Pose::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = v[r * 4 + c];
  return T;
}

std::array<double, 12> pose_to_row_major(const Pose& T) {
  std::array<double, 12> v{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) v[r * 4 + c] = T.matrix()(r, c);
  return v;
}

bool is_rigid(const Eigen::Matrix3d& R, double tol) {
  if (!R.allFinite()) return false;
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return ortho <= tol && std::abs(R.determinant() - 1.0) <= 3.0 * tol;
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

double rotation_angle(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

PoseGap pose_gap(const Pose& A, const Pose& B) {
  return {(A.translation() - B.translation()).norm(),
          rotation_angle(A.rotation().transpose() * B.rotation()) * 180.0 / M_PI};
}

PointCloud transformed(const PointCloud& cloud, const Pose& T) {
  PointCloud out(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d x = T * cloud[i].xyzd();
    out[i] = {float(x.x()), float(x.y()), float(x.z()), cloud[i].intensity};
  }
  return out;
}

std::string format_kitti_pose(const Pose& T) {
  const auto v = pose_to_row_major(T);
  std::string out;
  char buf[32];
  for (int i = 0; i < 12; ++i) {
    std::snprintf(buf, sizeof buf, i ? " %.9e" : "%.9e", v[i]);
    out += buf;
  }
  return out;
}

}  // namespace sp
