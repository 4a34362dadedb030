#include "odometry/constant_velocity.hpp"

namespace sp {

FrontEndResult ConstantVelocityFrontEnd::estimate(const Scan& /*scan*/, const MotionPrior& prior) {
  FrontEndResult r = FrontEndResult::from_motion(prior.T_last_curr);
  r.status = has_last_ ? FrontEndStatus::tracked : FrontEndStatus::initialising;
  has_last_ = true;
  return r;
}

}  // namespace sp
