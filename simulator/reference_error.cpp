#include "simulator/reference_error.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace sp {
namespace {
constexpr double kDeg = M_PI / 180.0;

// Rotation about the camera's axes (x right, y down, z forward): tilts about x and z, heading about y.
Eigen::Matrix3d camera_rotation(double tilt_x, double heading, double tilt_z) {
  return (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(tilt_z, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}
}  // namespace

ReferenceErrors::ReferenceErrors(const ReferenceConfig& c, std::uint64_t seed) : cfg_(c), rng_(hash_combine(seed, 0x7265666572ull)) {
  const double tilt_x = c.calibration_tilt_sigma_deg * kDeg * rng_.normal();
  const double heading = c.calibration_yaw_sigma_deg * kDeg * rng_.normal();
  const double tilt_z = c.calibration_tilt_sigma_deg * kDeg * rng_.normal();
  D_.linear() = camera_rotation(tilt_x, heading, tilt_z);
  scale_ = 1.0 + c.scale_sigma * rng_.normal();
  noise_.setZero();
}

Pose ReferenceErrors::next(const Pose& T) {
  // The stationary first-order autoregression x_i = rho x_(i-1) + sqrt(1 - rho^2) sigma w_i, started in
  // its stationary distribution.
  const double rho = first_ ? 0.0 : cfg_.noise_correlation;
  const double keep = std::sqrt(1.0 - rho * rho);
  const double sigma[6] = {cfg_.heading_noise_deg * kDeg, cfg_.tilt_noise_deg * kDeg, cfg_.tilt_noise_deg * kDeg,
                           cfg_.position_noise, cfg_.position_noise, cfg_.position_noise};
  for (int k = 0; k < 6; ++k) noise_[k] = rho * noise_[k] + keep * sigma[k] * rng_.normal();
  Pose N = Pose::Identity();
  N.linear() = camera_rotation(noise_[1], noise_[0], noise_[2]);
  N.translation() = noise_.tail<3>();
  // A motion the LiDAR sees as T is, in the reference's frame, D T D^-1 (scripts/reference_gap.py fits
  // the inverse map); its lengths carry the reference's scale.
  Pose S = T;
  S.translation() *= scale_;
  const Pose ref = D_ * S * D_.inverse() * N;
  if (first_) {
    ref0_inv_ = ref.inverse();
    first_ = false;
  }
  return ref0_inv_ * ref;
}

}  // namespace sp
