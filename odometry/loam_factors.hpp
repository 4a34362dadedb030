#pragma once
// The residuals of A-LOAM's odometry and mapping (../shared/reference/aloam.md, sections 2 and 3) as
// Ceres-style cost functors: operator()(q, t, residual) with q a unit quaternion in Eigen's (x, y, z, w)
// order and t a translation; the current point p is mapped by R(q) p + t into the reference frame
// (the last frame for odometry, the map for mapping). Plain templates on Eigen, so that this header does
// not need Ceres; pose_problem.cpp wraps them in Ceres cost functions with their closed-form Jacobians. A-LOAM's undistortion is
// off on KITTI, so there is no per-point time interpolation.
#include <Eigen/Geometry>

namespace sp {

template <class T>
Eigen::Matrix<T, 3, 1> transform_point(const T* q, const T* t, const Eigen::Vector3d& p) {
  const Eigen::Quaternion<T> rotation(q[3], q[0], q[1], q[2]);  // Eigen's constructor takes (w, x, y, z)
  return rotation * p.cast<T>() + Eigen::Matrix<T, 3, 1>(t[0], t[1], t[2]);
}

// [v]x: the matrix of v x (.), so that v x w = cross_matrix(v) w.
inline Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The Jacobian of R(q) p (+ t) in the quaternion's four coefficients (x, y, z, w), differentiating the
// formula Eigen's rotation applies, p + 2 w (u x p) + 2 u x (u x p) with u = (x, y, z): the derivatives
// that automatic differentiation of transform_point gives, in closed form. Its Jacobian in t is the identity.
inline Eigen::Matrix<double, 3, 4> point_jacobian_in_q(const double* q, const Eigen::Vector3d& p) {
  const Eigen::Vector3d u(q[0], q[1], q[2]);
  const double w = q[3];
  Eigen::Matrix<double, 3, 4> J;
  J.leftCols<3>() = -2.0 * w * cross_matrix(p) +
                    2.0 * (u.dot(p) * Eigen::Matrix3d::Identity() + u * p.transpose() - 2.0 * p * u.transpose());
  J.col(3) = 2.0 * u.cross(p);
  return J;
}

// Each factor's gradient_at(x): the Jacobian of its residuals in the mapped point x = R p + t; times
// point_jacobian_in_q it is the Jacobian in q (pose_problem.cpp's analytic cost functions).

// Edge: the line through a and b; residual ((Rp+t) - a) x ((Rp+t) - b) / |a - b|, whose norm is the
// point-to-line distance. 3 residuals.
struct PointToLineFactor {
  Eigen::Vector3d p, a, b;

  template <class T>
  bool operator()(const T* q, const T* t, T* residual) const {
    const Eigen::Matrix<T, 3, 1> x = transform_point(q, t, p);
    const Eigen::Matrix<T, 3, 1> cross = (x - a.cast<T>()).cross(x - b.cast<T>());
    const T inv_length = T(1.0 / (a - b).norm());
    for (int i = 0; i < 3; ++i) residual[i] = cross[i] * inv_length;
    return true;
  }
  // d((x - a) x (x - b)) = (b - a) x dx: the same at every x.
  Eigen::Matrix3d gradient_at(const Eigen::Vector3d& /*x*/) const { return cross_matrix((b - a) / (a - b).norm()); }
};

// Odometry plane: the plane through j, l, m; residual ((Rp+t) - j) . n with n the unit normal of
// (j - l) x (j - m). 1 residual.
struct PointToPlaneFactor {
  Eigen::Vector3d p, j, n;

  PointToPlaneFactor(const Eigen::Vector3d& p_, const Eigen::Vector3d& j_, const Eigen::Vector3d& l,
                     const Eigen::Vector3d& m)
      : p(p_), j(j_), n((j_ - l).cross(j_ - m).normalized()) {}

  template <class T>
  bool operator()(const T* q, const T* t, T* residual) const {
    residual[0] = (transform_point(q, t, p) - j.cast<T>()).dot(n.cast<T>());
    return true;
  }
  Eigen::Matrix<double, 1, 3> gradient_at(const Eigen::Vector3d& /*x*/) const { return n.transpose(); }
};

// Mapping plane in Hessian form n . x + d = 0 (|n| = 1); residual n . (Rp+t) + d. 1 residual.
struct PointToPlaneNormalFactor {
  Eigen::Vector3d p, n;
  double d;

  template <class T>
  bool operator()(const T* q, const T* t, T* residual) const {
    residual[0] = transform_point(q, t, p).dot(n.cast<T>()) + T(d);
    return true;
  }
  Eigen::Matrix<double, 1, 3> gradient_at(const Eigen::Vector3d& /*x*/) const { return n.transpose(); }
};

}  // namespace sp
