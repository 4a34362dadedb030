#include "odometry/front_end_factory.hpp"

#include "common/error.hpp"
#include "odometry/constant_velocity.hpp"

namespace sp {

std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg,
                                         const StickyPillarsFrontEndConfig& sp_cfg) {
  if (name == "loam") return std::make_unique<LaserOdometry>(cfg);
  if (name == "cv") return std::make_unique<ConstantVelocityFrontEnd>();
  if (name == "stickypillars") return std::make_unique<StickyPillarsFrontEnd>(sp_cfg, cfg);
  throw Error("unknown front-end '" + name + "' (expected loam, cv or stickypillars)");
}

}  // namespace sp
