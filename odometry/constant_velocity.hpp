#pragma once
// Constant-velocity front-end (F-LOAM, ../shared/reference/aloam.md section 6): it measures nothing, and the
// motion gate takes the prediction (the last refined motion) as the scan's motion; scan-to-map mapping
// registers it.
#include "odometry/front_end.hpp"

namespace sp {

class ConstantVelocityFrontEnd : public FrontEnd {
 public:
  std::string name() const override { return "cv"; }
  FrontEndResult estimate(const Scan& scan) override;
  void reset() override {}  // no reference scan to drop
  bool reads_features() const override { return false; }

 private:
  bool has_last_ = false;
};

}  // namespace sp
