#include "evaluation/registration_method.hpp"

#include "common/error.hpp"

namespace sp {
namespace {

// The A-LOAM frame-to-frame step on one pair: features of both scans, then laserOdometry from identity.
class LoamStep : public RegistrationMethod {
 public:
  explicit LoamStep(const RegistrationMethodsConfig& cfg) : cfg_(cfg) {}
  std::string name() const override { return "loam"; }
  std::string label() const override { return "A-LOAM frame-to-frame"; }
  RegistrationOutput align(const PointCloud& source, const PointCloud& target) override {
    LaserOdometry odom(cfg_.loam);  // fresh: no motion prior from another pair
    odom.estimate(extract_features(source, cfg_.features));
    const FrontEndResult r = odom.estimate(extract_features(target, cfg_.features));
    RegistrationOutput out;
    out.ok = r.status != FrontEndStatus::initialising;
    out.T_source_target = r.T_last_curr();
    return out;
  }

 private:
  RegistrationMethodsConfig cfg_;
};

}  // namespace

const std::vector<std::string>& registration_method_names() {
  static const std::vector<std::string> names = {"icp_p2p", "icp_p2plane", "gicp", "ndt", "loam"};
  return names;
}

std::unique_ptr<RegistrationMethod> make_registration_method(const std::string& name, const RegistrationMethodsConfig& cfg) {
  if (name == "loam") return std::make_unique<LoamStep>(cfg);
  if (name == "icp_p2p" || name == "icp_p2plane" || name == "gicp" || name == "ndt") return make_pcl_method(name, cfg.pcl);
  if (name == "stickypillars") throw Error("registration method 'stickypillars' is not available yet (it needs trained weights, issue [train])");
  throw Error("unknown registration method '" + name + "' (expected icp_p2p, icp_p2plane, gicp, ndt or loam)");
}

}  // namespace sp
