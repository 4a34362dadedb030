#include "evaluation/registration/registration_method.hpp"

#include "common/error.hpp"
#include "matcher/stickypillars.hpp"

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

// StickyPillars: key-points, pillars, network, Sinkhorn, mutual matches, robust SVD; refusals count as such.
class StickyPillarsRegistration : public RegistrationMethod {
 public:
  StickyPillarsRegistration(const MatcherConfig& cfg, const std::string& weights) : matcher_(cfg, weights) {}
  std::string name() const override { return "stickypillars"; }
  std::string label() const override { return "StickyPillars"; }
  RegistrationOutput align(const PointCloud& source, const PointCloud& target) override {
    const MatchResult r = matcher_.match(source, target);  // T_a_b maps target (b) points into source (a)
    RegistrationOutput out;
    out.ok = r.ok();
    out.T_source_target = r.T_a_b;
    return out;
  }

 private:
  StickyPillarsMatcher matcher_;
};

}  // namespace

const std::vector<std::string>& registration_method_names() {
  static const std::vector<std::string> names = {"icp_p2p", "icp_p2plane", "gicp", "ndt", "loam"};
  return names;
}

std::unique_ptr<RegistrationMethod> make_registration_method(const std::string& name, const RegistrationMethodsConfig& cfg) {
  if (name == "loam") return std::make_unique<LoamStep>(cfg);
  if (name == "icp_p2p" || name == "icp_p2plane" || name == "gicp" || name == "ndt") return make_pcl_method(name, cfg.pcl);
  if (name == "stickypillars") {
    return std::make_unique<StickyPillarsRegistration>(
        cfg.matcher, weights_or_default(cfg.stickypillars_weights, "bench.methods.stickypillars_weights"));
  }
  throw Error("unknown registration method '" + name +
              "' (expected icp_p2p, icp_p2plane, gicp, ndt, loam or stickypillars)");
}

}  // namespace sp
