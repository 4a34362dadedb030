#pragma once
// Constant-velocity front-end (F-LOAM, ../shared/reference/aloam.md section 6): predicts the relative
// motion of the current scan as the last refined one and leaves the registration to scan-to-map mapping.
#include "odometry/front_end.hpp"

namespace sp {

class ConstantVelocityFrontEnd : public FrontEnd {
 public:
  std::string name() const override { return "cv"; }
  FrontEndResult estimate(const Features& curr) override;
  void observe_refined(const Pose& T_last_curr) override { T_last_curr_ = T_last_curr; }
  void reset() override {}

 private:
  bool has_last_ = false;
  Pose T_last_curr_ = Pose::Identity();
};

}  // namespace sp
