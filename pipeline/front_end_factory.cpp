#include "pipeline/front_end_factory.hpp"

#include <algorithm>

#include "common/error.hpp"
#include "odometry/constant_velocity.hpp"
#include "odometry/laser_odometry.hpp"
#include "odometry/stickypillars_front_end.hpp"

namespace sp {

std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg,
                                         const StickyPillarsFrontEndConfig& sp_cfg) {
  if (name == "loam") return std::make_unique<LaserOdometry>(cfg);
  if (name == "cv") return std::make_unique<ConstantVelocityFrontEnd>();
  if (name == "stickypillars") return std::make_unique<StickyPillarsFrontEnd>(sp_cfg, cfg);
  throw Error("unknown front-end '" + name + "' (expected loam, cv or stickypillars)");
}

FrontEndSetup make_front_end(const PipelineConfig& cfg, std::size_t frame_skip) {
  FrontEndSetup s;
  s.front_end = make_front_end(cfg.frontend, cfg.odometry, cfg.stickypillars);
  s.mapping = cfg.mapping;
  s.gating.hypotheses = cfg.hypotheses;
  const std::size_t skip = std::max<std::size_t>(frame_skip, 1);
  s.gating.frame_skip = skip;
  if (cfg.frontend == "stickypillars") {
    const StickyPillarsFrontEndConfig& spc = cfg.stickypillars;
    // The plane leaf by frame delta (StickyPillarsFrontEndConfig::mapping_plane_leaf* has the measurements).
    const bool far = skip >= std::size_t(spc.mapping_far_skip);
    s.mapping.plane_leaf = skip == 1 ? spc.mapping_plane_leaf
                           : far     ? spc.mapping_plane_leaf_far_skipping
                                     : spc.mapping_plane_leaf_skipping;
    s.mapping.map_plane_leaf = skip == 1 ? spc.mapping_map_plane_leaf : 0.0;  // 0: the map takes the scan's leaf
    const std::size_t extra = std::size_t(spc.mapping_rounds_per_skip) * (skip - 1);
    s.mapping.rounds = int(std::min<std::size_t>(MappingConfig::kMaxRounds, std::size_t(s.mapping.rounds) + extra));
    s.gating.second_guess = {spc.second_guess, spc.second_guess_gap_m, spc.second_guess_gap_deg};
    s.gating.kinematics = {spc.max_acceleration > 0, spc.max_acceleration, spc.min_step_change_m};
  }
  return s;
}

}  // namespace sp
