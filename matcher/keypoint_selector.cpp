#include "matcher/keypoint_selector.hpp"

#include "common/error.hpp"
#include "matcher/structure_keypoints.hpp"

namespace sp {

void validate_keypoint_config(const KeypointConfig& cfg) {
  if (cfg.selector != "auto" && cfg.selector != "smoothness" && cfg.selector != "structure")
    throw Error("keypoints.selector: '" + cfg.selector +
                "' is not a key-point selector (expected auto, smoothness or structure)");
}

std::string effective_selector(const KeypointConfig& cfg) {
  validate_keypoint_config(cfg);
  return cfg.selector == "auto" ? "smoothness" : cfg.selector;
}

Keypoints select_keypoints(const PointCloud& cloud, const KeypointConfig& cfg) {
  return select_keypoints(cloud, split_rings_by_azimuth(cloud), cfg);
}

Keypoints select_keypoints(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg) {
  return effective_selector(cfg) == "structure" ? select_structure_keypoints(cloud, rings, cfg)
                                                : select_smoothness_keypoints(cloud, rings, cfg);
}

}  // namespace sp
