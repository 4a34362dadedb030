// The scene profiles as data: each is the set of world / route keys (configs/simulator.yaml's names) that
// differ from the struct defaults, the dense urban street. A profile is read like a config file over those
// defaults, so an unknown key or an out-of-range value in this table fails as it would in a user's YAML.
#include <map>
#include <string>

#include "common/config.hpp"
#include "common/error.hpp"
#include "simulator/sim_config.hpp"

namespace sp {
namespace {

const std::map<std::string, std::string>& profiles() {
  static const std::map<std::string, std::string> table = {
      // The struct defaults (KITTI 00, 07).
      {"urban", ""},
      // Detached houses, front yards, trees, hedges (KITTI 05, 06, 08).
      {"residential", R"(
world:
  parking_width: 2.2
  sidewalk_width: 2.0
  building_density: 0.7
  building_setback_min: 3
  building_setback_max: 9
  building_width_min: 8
  building_width_max: 16
  building_depth_min: 8
  building_depth_max: 12
  building_height_min: 5
  building_height_max: 10
  building_gap_min: 3
  building_gap_max: 14
  balcony_probability: 0.15
  trees_per_100m: 8
  hedges_per_100m: 3
  bushes_per_100m: 14
  clutter_per_100m: 3
  cross_fences_per_100m: 1.0   # property boundaries between houses
  building_sections_max: 2
  fences_per_100m: 3
  parked_cars_per_100m: 5
  oncoming_per_km: 5
  same_direction_per_km: 1.5
route:
  block_min: 90
  block_max: 180
  cruise_speed: 9
)"},
      // Few structures, guard rails, high speed: the hard case (KITTI 01).
      {"highway", R"(
world:
  lanes_same: 3
  lanes_opposite: 3
  ego_lane: 1
  parking_width: 0
  median_width: 4
  shoulder_width: 2.5
  sidewalk_width: 0
  verge_width: 3
  corridor_width: 110
  terrain_roughness: 1.5
  max_slope: 0.02
  building_density: 0.03
  building_setback_min: 20
  building_setback_max: 60
  building_gap_min: 80
  building_gap_max: 400
  building_height_min: 6
  building_height_max: 15
  trees_per_100m: 0.8
  forest_density: 0.01
  poles_per_100m: 0.5
  signs_per_100m: 0.4
  walls_per_100m: 0
  fences_per_100m: 0.3
  hedges_per_100m: 0
  bushes_per_100m: 5
  clutter_per_100m: 0.3
  parked_cars_per_100m: 0
  guard_rails: true
  median_barrier: true
  noise_barriers_per_100m: 0.15
  gantries_per_km: 1.5
  overpasses_per_km: 0.6
  oncoming_per_km: 12
  same_direction_per_km: 8
  lead_vehicle_probability: 0.3
route:
  grid: false
  straight_min: 300
  straight_max: 1200
  arc_radius_min: 500
  arc_radius_max: 1500
  arc_angle_min_deg: 10
  arc_angle_max_deg: 45
  cruise_speed: 23
  speed_variation: 0.08
  stop_probability: 0
)"},
      // Rural road, fields, forests, occasional farms (KITTI 03, 09, 10).
      {"country", R"(
world:
  parking_width: 0
  shoulder_width: 0.5
  sidewalk_width: 0
  verge_width: 2.0
  corridor_width: 90
  terrain_roughness: 2.0
  max_slope: 0.05
  building_density: 0.12
  building_setback_min: 6
  building_setback_max: 25
  building_width_min: 8
  building_width_max: 25
  building_height_min: 5
  building_height_max: 10
  building_gap_min: 30
  building_gap_max: 150
  balcony_probability: 0
  trees_per_100m: 6
  forest_density: 0.12
  poles_per_100m: 2
  signs_per_100m: 0.8
  walls_per_100m: 0.2
  fences_per_100m: 2
  hedges_per_100m: 1.5
  bushes_per_100m: 12
  clutter_per_100m: 0.5
  cross_fences_per_100m: 1.5
  gantries_per_km: 0.2
  building_sections_max: 2
  parked_cars_per_100m: 0
  guard_rails: false
  oncoming_per_km: 4
  same_direction_per_km: 1
  lead_vehicle_probability: 0.3
route:
  grid: false
  straight_min: 80
  straight_max: 400
  arc_radius_min: 60
  arc_radius_max: 300
  arc_angle_min_deg: 20
  arc_angle_max_deg: 100
  cruise_speed: 14
  speed_variation: 0.15
  stop_probability: 0
)"},
  };
  return table;
}

// The world and route of a profile, as the sections of one YAML document.
struct ProfileSections {
  WorldConfig& world;
  RouteConfig& route;
  template <class V>
  void visit(V& v) {
    v.section("world", world);
    v.section("route", route);
  }
};

}  // namespace

bool is_known_profile(const std::string& p) { return profiles().count(p) > 0; }

void apply_profile(const std::string& profile, WorldConfig& w, RouteConfig& r) {
  const auto it = profiles().find(profile);
  if (it == profiles().end())
    throw Error("unknown profile '" + profile + "' (expected urban, residential, highway or country)");
  w = WorldConfig{};
  r = RouteConfig{};
  ProfileSections sections{w, r};
  read_config_string(it->second, "profile " + profile, sections);
}

}  // namespace sp
