#include "simulator/sim_config.hpp"

#include "common/error.hpp"

namespace sp {

bool is_known_profile(const std::string& p) {
  return p == "urban" || p == "residential" || p == "highway" || p == "country";
}

void apply_profile(const std::string& profile, WorldConfig& w, RouteConfig& r) {
  w = WorldConfig{};
  r = RouteConfig{};
  if (profile == "urban") {
    return;  // the struct defaults are the dense urban street (KITTI 00, 07)
  }
  if (profile == "residential") {  // detached houses, front yards, trees, hedges (KITTI 05, 06, 08)
    w.parking_width = 2.2;
    w.sidewalk_width = 2.0;
    w.building_density = 0.7;
    w.building_setback_min = 3, w.building_setback_max = 9;
    w.building_width_min = 8, w.building_width_max = 16;
    w.building_depth_min = 8, w.building_depth_max = 12;
    w.building_height_min = 5, w.building_height_max = 10;
    w.building_gap_min = 3, w.building_gap_max = 14;
    w.balcony_probability = 0.15;
    w.trees_per_100m = 8;
    w.hedges_per_100m = 3;
    w.bushes_per_100m = 14;
    w.clutter_per_100m = 3;
    w.cross_fences_per_100m = 1.0;  // property boundaries between houses
    w.building_sections_max = 2;
    w.fences_per_100m = 3;
    w.parked_cars_per_100m = 5;
    w.oncoming_per_km = 5;
    w.same_direction_per_km = 1.5;
    r.block_min = 90, r.block_max = 180;
    r.cruise_speed = 9;
    return;
  }
  if (profile == "highway") {  // few structures, guard rails, high speed: the hard case (KITTI 01)
    w.lanes_same = 3, w.lanes_opposite = 3, w.ego_lane = 1;
    w.parking_width = 0;
    w.median_width = 4;
    w.shoulder_width = 2.5;
    w.sidewalk_width = 0;
    w.verge_width = 3;
    w.corridor_width = 110;
    w.terrain_roughness = 1.5;
    w.max_slope = 0.02;
    w.building_density = 0.03;
    w.building_setback_min = 20, w.building_setback_max = 60;
    w.building_gap_min = 80, w.building_gap_max = 400;
    w.building_height_min = 6, w.building_height_max = 15;
    w.trees_per_100m = 0.8;
    w.forest_density = 0.01;
    w.poles_per_100m = 0.5;
    w.signs_per_100m = 0.4;
    w.walls_per_100m = 0;
    w.fences_per_100m = 0.3;
    w.hedges_per_100m = 0;
    w.bushes_per_100m = 5;
    w.clutter_per_100m = 0.3;
    w.parked_cars_per_100m = 0;
    w.guard_rails = true;
    w.median_barrier = true;
    w.noise_barriers_per_100m = 0.15;
    w.gantries_per_km = 1.5;
    w.overpasses_per_km = 0.6;
    w.oncoming_per_km = 12;
    w.same_direction_per_km = 8;
    w.lead_vehicle_probability = 0.3;
    r.grid = false;
    r.straight_min = 300, r.straight_max = 1200;
    r.arc_radius_min = 500, r.arc_radius_max = 1500;
    r.arc_angle_min_deg = 10, r.arc_angle_max_deg = 45;
    r.cruise_speed = 23;
    r.speed_variation = 0.08;
    r.stop_probability = 0;
    return;
  }
  if (profile == "country") {  // rural road, fields, forests, occasional farms (KITTI 03, 09, 10)
    w.parking_width = 0;
    w.shoulder_width = 0.5;
    w.sidewalk_width = 0;
    w.verge_width = 2.0;
    w.corridor_width = 90;
    w.terrain_roughness = 2.0;
    w.max_slope = 0.05;
    w.building_density = 0.12;
    w.building_setback_min = 6, w.building_setback_max = 25;
    w.building_width_min = 8, w.building_width_max = 25;
    w.building_height_min = 5, w.building_height_max = 10;
    w.building_gap_min = 30, w.building_gap_max = 150;
    w.balcony_probability = 0;
    w.trees_per_100m = 6;
    w.forest_density = 0.12;
    w.poles_per_100m = 2;
    w.signs_per_100m = 0.8;
    w.walls_per_100m = 0.2;
    w.fences_per_100m = 2;
    w.hedges_per_100m = 1.5;
    w.bushes_per_100m = 12;
    w.clutter_per_100m = 0.5;
    w.cross_fences_per_100m = 1.5;
    w.gantries_per_km = 0.2;
    w.building_sections_max = 2;
    w.parked_cars_per_100m = 0;
    w.guard_rails = false;
    w.oncoming_per_km = 4;
    w.same_direction_per_km = 1;
    w.lead_vehicle_probability = 0.3;
    r.grid = false;
    r.straight_min = 80, r.straight_max = 400;
    r.arc_radius_min = 60, r.arc_radius_max = 300;
    r.arc_angle_min_deg = 20, r.arc_angle_max_deg = 100;
    r.cruise_speed = 14;
    r.speed_variation = 0.15;
    r.stop_probability = 0;
    return;
  }
  throw Error("unknown profile '" + profile + "' (expected urban, residential, highway or country)");
}

}  // namespace sp
