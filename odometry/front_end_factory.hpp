#pragma once
// The one place that knows the front-ends by name. Every front-end gets the same motion gate and the same
// map (pipeline/motion_gate.hpp, MappingConfig), so the pipeline never asks which front-end it runs.
#include <memory>
#include <string>

#include "odometry/front_end.hpp"
#include "odometry/laser_odometry.hpp"
#include "odometry/stickypillars_front_end.hpp"

namespace sp {

// "loam" (A-LOAM frame-to-frame), "cv" (constant velocity) or "stickypillars"; anything else, or
// StickyPillars without usable weights, throws sp::Error with a clear message.
std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg,
                                         const StickyPillarsFrontEndConfig& sp_cfg = {});

}  // namespace sp
