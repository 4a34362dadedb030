#include "odometry/front_end.hpp"

#include "common/error.hpp"
#include "odometry/constant_velocity.hpp"
#include "odometry/laser_odometry.hpp"
#include "odometry/stickypillars_front_end.hpp"

namespace sp {

const char* to_string(FrontEndStatus status) {
  switch (status) {
    case FrontEndStatus::tracked: return "tracked";
    case FrontEndStatus::few_correspondences: return "few_correspondences";
    case FrontEndStatus::initialising: return "initialising";
  }
  return "?";
}

Pose FrontEndResult::T_last_curr() const {
  Pose T = Pose::Identity();
  T.linear() = q_last_curr.normalized().toRotationMatrix();
  T.translation() = t_last_curr;
  return T;
}

std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg) {
  return make_front_end(name, cfg, StickyPillarsFrontEndConfig{});
}

std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg,
                                         const StickyPillarsFrontEndConfig& sp_cfg) {
  if (name == "loam") return std::make_unique<LaserOdometry>(cfg);
  if (name == "cv") return std::make_unique<ConstantVelocityFrontEnd>();
  if (name == "stickypillars") return std::make_unique<StickyPillarsFrontEnd>(sp_cfg, cfg);
  throw Error("unknown front-end '" + name + "' (expected loam, cv or stickypillars)");
}

}  // namespace sp
