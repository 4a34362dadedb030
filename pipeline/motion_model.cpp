#include "pipeline/motion_model.hpp"

namespace sp {

void MotionModel::observe(const Pose& T_w_last, const Pose& T_w_curr) {
  prior_.T_last_curr = T_w_last.inverse() * T_w_curr;
  ++observed_;
  prior_.known = observed_ >= known_after_;
}

}  // namespace sp
