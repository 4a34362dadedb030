#include "odometry/constant_velocity.hpp"

namespace sp {

FrontEndResult ConstantVelocityFrontEnd::estimate(const Features& /*curr*/) {
  FrontEndResult r;
  r.q_last_curr = Eigen::Quaterniond(T_last_curr_.rotation()).normalized();
  r.t_last_curr = T_last_curr_.translation();
  r.status = has_last_ ? FrontEndStatus::tracked : FrontEndStatus::initialising;
  has_last_ = true;
  return r;
}

}  // namespace sp
