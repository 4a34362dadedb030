// The realism levels as data, like the profiles (simulator/profiles.cpp): each is the set of sensor and
// reference keys (configs/simulator.yaml's names) that differ from the struct defaults, the `basic` level.
// The `kitti` sizes are measurements on real data, each with the command that makes it in docs/realism.md.
#include <map>
#include <string>

#include "common/config.hpp"
#include "common/error.hpp"
#include "simulator/sim_config.hpp"

namespace sp {
namespace {

const std::map<std::string, std::string>& levels() {
  static const std::map<std::string, std::string> table = {
      // Exact geometry: every point on the surface its beam hit, the reference the exact trajectory.
      {"clean", R"(
sensor:
  elevation_jitter_deg: 0
  azimuth_jitter_deg: 0
  range_noise_sigma: 0
  dropout_probability: 0
  intensity_noise: 0
  laser_gain_spread: 0
  elevation_bias_deg: 0
)"},
      // The struct defaults: the HDL-64E's range noise and dropouts, KITTI's elevation artefact.
      {"basic", ""},
      {"kitti", R"(
sensor:
  laser_height_error: 0.006        # per-laser road offsets of real scans (sp_scan_stats): 0.63-0.72 cm
  mixed_pixel_probability: 0.09    # mixed share of real depth edges 8-12 % (sp_scan_stats)
  ego_half_width: 0.75             # the car's shadow of 13 real scans (scripts/ego_shadow.py)
  ego_hood_front: 2.25
  ego_trunk_rear: -2.1
  ego_occluders_deg: [279, 304, -30, -16.6, 156, 165, -19.7, -14.0, 196, 205, -19.7, -14.0]
reference:
  calibration_yaw_sigma_deg: 0.255 # SemanticKITTI against the official 00 (scripts/reference_gap.py)
  calibration_tilt_sigma_deg: 0.026
  scale_sigma: 0.0028
  heading_noise_deg: 0.42          # the wander over 100 frames; the correlation from the steps' spread
  tilt_noise_deg: 0.10
  position_noise: 0.083
  noise_correlation: 0.97
)"},
  };
  return table;
}

struct RealismSections {
  SensorConfig& sensor;
  ReferenceConfig& reference;
  template <class V>
  void visit(V& v) {
    v.section("sensor", sensor);
    v.section("reference", reference);
  }
};

}  // namespace

bool is_known_realism(const std::string& level) { return levels().count(level) > 0; }

void apply_realism(const std::string& level, SensorConfig& sensor, ReferenceConfig& reference) {
  const auto it = levels().find(level);
  if (it == levels().end()) throw Error("unknown realism level '" + level + "' (expected clean, basic or kitti)");
  sensor = SensorConfig{};
  reference = ReferenceConfig{};
  RealismSections sections{sensor, reference};
  read_config_string(it->second, "realism " + level, sections);
}

}  // namespace sp
