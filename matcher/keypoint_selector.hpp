#pragma once
// The key-point selector by name (KeypointConfig::selector): the paper's smoothness selector
// (matcher/keypoints.hpp) or the structure centres (matcher/structure_keypoints.hpp), which builds on it.
#include <string>

#include "common/point_cloud.hpp"
#include "data/rings.hpp"
#include "matcher/keypoints.hpp"
#include "matcher/matcher_config.hpp"

namespace sp {

// Throws sp::Error naming the value when cfg.selector is not "auto", "smoothness" or "structure".
void validate_keypoint_config(const KeypointConfig& cfg);

// The selector select_keypoints runs: cfg.selector, "smoothness" for "auto" (no weights to ask; the matcher
// resolves "auto" from its weights first, StickyPillarsMatcher).
std::string effective_selector(const KeypointConfig& cfg);

// The key-points of effective_selector(cfg): select_smoothness_keypoints or select_structure_keypoints.
Keypoints select_keypoints(const PointCloud& cloud, const KeypointConfig& cfg);
Keypoints select_keypoints(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg);

}  // namespace sp
