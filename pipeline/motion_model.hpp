#pragma once
// The one motion model of the odometry: constant velocity in the refined trajectory. The prior of each scan
// is the last refined motion T_last_curr = T_w_last^-1 T_w_curr; the front-ends predict or gate with it, the
// map's guesses start from it, and a degenerate scan takes it as its pose.
#include "common/pose.hpp"
#include "odometry/front_end.hpp"

namespace sp {

class MotionModel {
 public:
  // The prior is known (gates the front-end) once known_after refined motions were observed.
  explicit MotionModel(int known_after = 1) : known_after_(known_after) {}
  // The prior of the next scan (the identity, not known, before the first refined motion).
  const MotionPrior& prior() const { return prior_; }
  const Pose& T_last_curr() const { return prior_.T_last_curr; }
  // The constant-velocity pose of the next scan after T_w_last.
  Pose predict(const Pose& T_w_last) const { return T_w_last * prior_.T_last_curr; }
  // The refined poses of the last and the current scan.
  void observe(const Pose& T_w_last, const Pose& T_w_curr);

 private:
  MotionPrior prior_;
  int known_after_;
  int observed_ = 0;
};

}  // namespace sp
