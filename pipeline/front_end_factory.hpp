#pragma once
// The one place that knows the front-ends by name: builds one, and the mapping settings and gating policy
// that go with it (StickyPillars maps with its own plane leaf, more rounds per skipped frame, and a
// second guess), so that the pipeline itself never asks which front-end it runs.
#include <cstddef>
#include <memory>
#include <string>

#include "mapping/laser_mapping.hpp"
#include "odometry/front_end.hpp"
#include "pipeline/gating.hpp"
#include "pipeline/pipeline_config.hpp"

namespace sp {

// "loam" (A-LOAM frame-to-frame), "cv" (constant velocity) or "stickypillars"; anything else, or
// StickyPillars without usable weights, throws sp::Error with a clear message.
std::unique_ptr<FrontEnd> make_front_end(const std::string& name, const LaserOdometryConfig& cfg,
                                         const StickyPillarsFrontEndConfig& sp_cfg = {});

struct FrontEndSetup {
  std::unique_ptr<FrontEnd> front_end;
  MappingConfig mapping;  // cfg.mapping with the front-end's settings
  GatingPolicy gating;    // cfg.hypotheses and the front-end's second guess
};

// frame_skip: the frame delta between processed scans (sp_odom --skip), >= 1.
FrontEndSetup make_front_end(const PipelineConfig& cfg, std::size_t frame_skip);

}  // namespace sp
