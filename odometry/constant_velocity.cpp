#include "odometry/constant_velocity.hpp"

namespace sp {

FrontEndResult ConstantVelocityFrontEnd::estimate(const Scan& /*scan*/) {
  FrontEndResult r;
  r.status = has_last_ ? FrontEndStatus::predicted : FrontEndStatus::initialising;
  has_last_ = true;
  return r;
}

}  // namespace sp
