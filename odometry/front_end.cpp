#include "odometry/front_end.hpp"

namespace sp {

const char* to_string(FrontEndStatus status) {
  switch (status) {
    case FrontEndStatus::tracked: return "tracked";
    case FrontEndStatus::few_correspondences: return "few_correspondences";
    case FrontEndStatus::initialising: return "initialising";
    case FrontEndStatus::ambiguous: return "ambiguous";
    case FrontEndStatus::refused: return "refused";
    case FrontEndStatus::predicted: return "predicted";
  }
  return "?";
}

bool measured(FrontEndStatus status) {
  return status == FrontEndStatus::tracked || status == FrontEndStatus::few_correspondences;
}

Pose FrontEndResult::T_last_curr() const {
  Pose T = Pose::Identity();
  T.linear() = q_last_curr.normalized().toRotationMatrix();
  T.translation() = t_last_curr;
  return T;
}

FrontEndResult FrontEndResult::from_motion(const Pose& T_last_curr) {
  FrontEndResult r;
  r.q_last_curr = Eigen::Quaterniond(T_last_curr.rotation()).normalized();
  r.t_last_curr = T_last_curr.translation();
  return r;
}

}  // namespace sp
