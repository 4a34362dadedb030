#pragma once
// Constant-velocity front-end (F-LOAM, ../shared/reference/aloam.md section 6): the relative motion of the
// current scan is the motion model's prior (the last refined one); scan-to-map mapping registers it.
#include "odometry/front_end.hpp"

namespace sp {

class ConstantVelocityFrontEnd : public FrontEnd {
 public:
  std::string name() const override { return "cv"; }
  FrontEndResult estimate(const Scan& scan, const MotionPrior& prior) override;
  void reset() override {}

 private:
  bool has_last_ = false;
};

}  // namespace sp
