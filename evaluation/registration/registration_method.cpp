#include "evaluation/registration/registration_method.hpp"

#include "common/error.hpp"
#include "odometry/front_end_factory.hpp"

namespace sp {
namespace {

// An odometry front-end (odometry/front_end_factory.hpp: A-LOAM's step, StickyPillars) on one pair from
// identity: the source scan as its reference, the target's measured motion. No motion gate and no map: the
// benchmark measures the registration itself.
class FrontEndRegistration : public RegistrationMethod {
 public:
  FrontEndRegistration(const std::string& name, std::string label, const RegistrationMethodsConfig& cfg)
      : name_(name), label_(std::move(label)), features_(cfg.features),
        front_end_(make_front_end(name, cfg.loam, name == "stickypillars" ? stickypillars_config(cfg)
                                                                          : StickyPillarsFrontEndConfig{})) {}
  std::string name() const override { return name_; }
  std::string label() const override { return label_; }
  RegistrationOutput align(const PointCloud& source, const PointCloud& target) override {
    front_end_->reset();  // no motion from another pair
    const bool features = front_end_->reads_features();
    const Features fs = features ? extract_features(source, features_) : Features{};
    const Features ft = features ? extract_features(target, features_) : Features{};
    front_end_->estimate(Scan{source, fs});
    const FrontEndResult r = front_end_->estimate(Scan{target, ft});  // T_last_curr maps target into source
    RegistrationOutput out;
    out.ok = measured(r.status);
    out.T_source_target = r.T_last_curr();
    return out;
  }

 private:
  // The matcher alone as sp_match runs it (the benchmark's matcher config), its refusals counted as such;
  // missing weights are named by the benchmark's own key.
  static StickyPillarsFrontEndConfig stickypillars_config(const RegistrationMethodsConfig& cfg) {
    StickyPillarsFrontEndConfig c;
    c.weights = weights_or_default(cfg.stickypillars_weights, "bench.methods.stickypillars_weights");
    c.matcher = cfg.matcher;
    return c;
  }

  std::string name_, label_;
  FeatureConfig features_;
  std::unique_ptr<FrontEnd> front_end_;
};

}  // namespace

const std::vector<std::string>& registration_method_names() {
  static const std::vector<std::string> names = {"icp_p2p", "icp_p2plane", "gicp", "ndt", "loam"};
  return names;
}

std::unique_ptr<RegistrationMethod> make_registration_method(const std::string& name, const RegistrationMethodsConfig& cfg) {
  if (name == "loam") return std::make_unique<FrontEndRegistration>(name, "A-LOAM frame-to-frame", cfg);
  if (name == "icp_p2p" || name == "icp_p2plane" || name == "gicp" || name == "ndt") return make_pcl_method(name, cfg.pcl);
  if (name == "stickypillars") return std::make_unique<FrontEndRegistration>(name, "StickyPillars", cfg);
  throw Error("unknown registration method '" + name +
              "' (expected icp_p2p, icp_p2plane, gicp, ndt, loam or stickypillars)");
}

}  // namespace sp
