#pragma once
// Every tunable number of the KITTI-format LiDAR simulator, with KITTI / HDL-64E defaults.
// Loadable from YAML (configs/simulator.yaml); each run writes its effective config beside the sequence.
#include <string>
#include <vector>

#include "common/config.hpp"

namespace sp {

// Velodyne HDL-64E as mounted on the KITTI car.
struct SensorConfig {
  int columns = 2016;                 // azimuth steps a revolution: ~0.179 deg, ~2000 points a ring (KITTI)
  double upper_top_deg = 2.0;         // upper block: 32 lasers, ~1/3 deg spacing
  double upper_bottom_deg = -8.33;
  double lower_top_deg = -8.87;       // lower block: 32 lasers, ~1/2 deg spacing
  double lower_bottom_deg = -24.87;
  double elevation_jitter_deg = 0.04; // fixed per-laser calibration irregularity
  double azimuth_jitter_deg = 0.01;
  double mount_height = 1.73;         // sensor above the road (KITTI)
  double min_range = 1.0;
  double max_range = 120.0;
  double range_noise_sigma = 0.02;    // HDL-64E: ~2 cm
  double dropout_probability = 0.004; // random missing returns
  // Apparent reflectance detected with 50 % probability at max_range; received power ~ rho / r^2, so
  // ordinary surfaces (rho ~ 0.3-0.5) fade out at 50-80 m, as KITTI's scans do.
  double detection_reference = 1.1;
  double detection_softness = 0.25;   // width of the detection threshold in log power
  double intensity_noise = 0.2;       // relative noise on reflectance
  double laser_gain_spread = 0.15;    // per-laser intensity gain in [1 - s, 1 + s]
  // KITTI's scans carry a known intrinsic-calibration artefact: every point sits about 0.205 deg too low
  // (loaders such as KISS-ICP correct it). Simulated scans reproduce it; 0 gives ideal geometry.
  double elevation_bias_deg = 0.205;
  // Ego vehicle (sensor frame): the lowest beams end on the hood and trunk and return nothing.
  double ego_half_width = 0.9;
  double ego_hood_front = 2.5, ego_hood_rear = 0.9, ego_hood_top = -0.9;
  double ego_trunk_front = -0.9, ego_trunk_rear = -2.6, ego_trunk_top = -0.75;
  // Other fixed occluders on the car (masts, camera housings), as windows of the sensor's view: groups of
  // four numbers azimuth_min, azimuth_max, elevation_min, elevation_max in degrees (azimuth from the front
  // towards the left, 0-360). Empty: none. docs/realism.md, "The car's own shadow".
  std::vector<double> ego_occluders_deg;
  double rate_hz = 10.0;
  bool motion_distortion = false;     // per-point sensor motion along the sweep
  // Intrinsic calibration errors of one sensor unit, fixed per laser and drawn per unit (unit_seed): the
  // reported point differs from where the beam hit, unlike elevation_jitter_deg, which moves the beam
  // itself. laser_height_error: the std of a per-laser vertical offset (a residual of the factory's
  // vertOffsetCorrection), docs/realism.md "Per-laser offsets".
  double laser_height_error = 0.0;
  int unit_seed = 1;
  // Mixed pixels: the share of depth edges (a jump of more than mixed_pixel_jump between neighbouring
  // columns of a ring) where the beam on the far side also sees the near surface and reports a range in
  // between. docs/realism.md, "The scans".
  double mixed_pixel_probability = 0.0;
  double mixed_pixel_jump = 1.0;

  template <class V>
  void visit(V& v) {
    v("columns", columns, {360, 10000});
    v("upper_top_deg", upper_top_deg, {-30, 30});
    v("upper_bottom_deg", upper_bottom_deg, {-30, 30});
    v("lower_top_deg", lower_top_deg, {-30, 30});
    v("lower_bottom_deg", lower_bottom_deg, {-30, 30});
    v("elevation_jitter_deg", elevation_jitter_deg, {0, 1});
    v("azimuth_jitter_deg", azimuth_jitter_deg, {0, 1});
    v("mount_height", mount_height, {0.2, 10});
    v("min_range", min_range, {0, 10});
    v("max_range", max_range, {1, 1000});
    v("range_noise_sigma", range_noise_sigma, {0, 1});
    v("dropout_probability", dropout_probability, {0, 1});
    v("detection_reference", detection_reference, {1e-3, 10});
    v("detection_softness", detection_softness, {1e-3, 5});
    v("intensity_noise", intensity_noise, {0, 1});
    v("laser_gain_spread", laser_gain_spread, {0, 0.9});
    v("elevation_bias_deg", elevation_bias_deg, {-2, 2});
    v("ego_half_width", ego_half_width, {0, 5});
    v("ego_hood_front", ego_hood_front, {-10, 10});
    v("ego_hood_rear", ego_hood_rear, {-10, 10});
    v("ego_hood_top", ego_hood_top, {-10, 10});
    v("ego_trunk_front", ego_trunk_front, {-10, 10});
    v("ego_trunk_rear", ego_trunk_rear, {-10, 10});
    v("ego_trunk_top", ego_trunk_top, {-10, 10});
    v("ego_occluders_deg", ego_occluders_deg, {-90, 360});
    v("rate_hz", rate_hz, {0.1, 100});
    v("motion_distortion", motion_distortion);
    v("laser_height_error", laser_height_error, {0, 0.5});
    v("unit_seed", unit_seed, {0, 2147483647});
    v("mixed_pixel_probability", mixed_pixel_probability, {0, 1});
    v("mixed_pixel_jump", mixed_pixel_jump, {0.01, 100});
  }
};

// How the written reference (poses/NN.txt) departs from the exact trajectory, as a GPS/IMU reference moved
// into the camera frame through a calibration does (docs/realism.md "The reference"); the exact trajectory
// is then written to truth/NN.txt for training labels. All drawn per sequence from the seed; 0: exact.
struct ReferenceConfig {
  // A rotation between the LiDAR and the frame the reference is given in: yaw about the vertical, tilt
  // about each horizontal axis (standard deviations of the draw).
  double calibration_yaw_sigma_deg = 0.0;
  double calibration_tilt_sigma_deg = 0.0;
  double scale_sigma = 0.0;  // the reference's lengths against the scans' (relative)
  // Noise on each absolute pose: heading, roll / pitch and position, correlated from frame to frame with
  // the lag-1 coefficient noise_correlation (a first-order autoregression, stationary at these sigmas).
  double heading_noise_deg = 0.0;
  double tilt_noise_deg = 0.0;
  double position_noise = 0.0;
  double noise_correlation = 0.0;

  bool exact() const {
    return calibration_yaw_sigma_deg == 0 && calibration_tilt_sigma_deg == 0 && scale_sigma == 0 &&
           heading_noise_deg == 0 && tilt_noise_deg == 0 && position_noise == 0;
  }
  template <class V>
  void visit(V& v) {
    v("calibration_yaw_sigma_deg", calibration_yaw_sigma_deg, {0, 5});
    v("calibration_tilt_sigma_deg", calibration_tilt_sigma_deg, {0, 5});
    v("scale_sigma", scale_sigma, {0, 0.1});
    v("heading_noise_deg", heading_noise_deg, {0, 5});
    v("tilt_noise_deg", tilt_noise_deg, {0, 5});
    v("position_noise", position_noise, {0, 1});
    v("noise_correlation", noise_correlation, {0, 0.99});
  }
};

// What the world along the route looks like. Presets per profile (profile_preset); YAML overrides fields.
struct WorldConfig {
  // Road cross-section (metres). The ego vehicle drives in lane `ego_lane` counted from the right.
  double lane_width = 3.5;
  int lanes_same = 1;
  int lanes_opposite = 1;
  int ego_lane = 0;
  double parking_width = 2.3;      // parking lane on the right (0: none)
  double median_width = 0.0;       // separated carriageways (highway)
  double shoulder_width = 0.0;     // paved shoulder beyond the outer lane
  double sidewalk_width = 3.0;     // raised sidewalk (0: none, then an unpaved verge)
  double verge_width = 1.5;
  double curb_height = 0.15;
  double road_crown = 0.02;        // cross slope from the centre line to the edges
  double corridor_width = 60.0;    // terrain is modelled this far from the route
  double terrain_roughness = 0.4;  // metres of relief far from the road
  double max_slope = 0.03;         // procedural routes: longitudinal grade
  // Buildings (0 density: none).
  double building_density = 0.85;  // probability that a frontage slot holds a building
  double building_setback_min = 1.0, building_setback_max = 6.0;
  double building_width_min = 10, building_width_max = 30;
  double building_depth_min = 8, building_depth_max = 16;
  double building_height_min = 7, building_height_max = 22;
  double building_gap_min = 0.0, building_gap_max = 8.0;
  double balcony_probability = 0.3;
  // Street furniture and vegetation, per 100 m of road side.
  double trees_per_100m = 5;
  double forest_density = 0.0;     // trees per 100 m^2 beyond the verge (country)
  double poles_per_100m = 3;
  double signs_per_100m = 1.5;
  double walls_per_100m = 1.0;
  double fences_per_100m = 1.0;
  double hedges_per_100m = 0.5;
  double bushes_per_100m = 6;      // shrubs beyond the sidewalk / verge
  double clutter_per_100m = 4;     // bins, bollards, standing pedestrians on the sidewalk / verge
  int building_sections_max = 3;   // a frontage building is 1..n sections of own height and setback
  double parked_cars_per_100m = 5; // on the parking lane
  bool guard_rails = false;
  bool median_barrier = false;
  double noise_barriers_per_100m = 0.0;
  // Structure facing the direction of travel (it constrains the motion along the road).
  double gantries_per_km = 0.0;      // overhead sign gantries
  double overpasses_per_km = 0.0;    // bridges across the road
  double cross_fences_per_100m = 0.0;  // field boundaries running away from the road
  // Traffic (per km of route).
  double oncoming_per_km = 10;
  double same_direction_per_km = 3;
  double lead_vehicle_probability = 0.5;

  template <class V>
  void visit(V& v) {
    v("lane_width", lane_width, {2, 6});
    v("lanes_same", lanes_same, {1, 6});
    v("lanes_opposite", lanes_opposite, {0, 6});
    v("ego_lane", ego_lane, {0, 5});
    v("parking_width", parking_width, {0, 5});
    v("median_width", median_width, {0, 30});
    v("shoulder_width", shoulder_width, {0, 5});
    v("sidewalk_width", sidewalk_width, {0, 10});
    v("verge_width", verge_width, {0, 10});
    v("curb_height", curb_height, {0, 0.5});
    v("road_crown", road_crown, {0, 0.1});
    v("corridor_width", corridor_width, {10, 300});
    v("terrain_roughness", terrain_roughness, {0, 10});
    v("max_slope", max_slope, {0, 0.15});
    v("building_density", building_density, {0, 1});
    v("building_setback_min", building_setback_min, {0, 100});
    v("building_setback_max", building_setback_max, {0, 100});
    v("building_width_min", building_width_min, {2, 200});
    v("building_width_max", building_width_max, {2, 200});
    v("building_depth_min", building_depth_min, {2, 100});
    v("building_depth_max", building_depth_max, {2, 100});
    v("building_height_min", building_height_min, {2, 200});
    v("building_height_max", building_height_max, {2, 200});
    v("building_gap_min", building_gap_min, {0, 1000});
    v("building_gap_max", building_gap_max, {0, 1000});
    v("balcony_probability", balcony_probability, {0, 1});
    v("trees_per_100m", trees_per_100m, {0, 100});
    v("forest_density", forest_density, {0, 10});
    v("poles_per_100m", poles_per_100m, {0, 100});
    v("signs_per_100m", signs_per_100m, {0, 100});
    v("walls_per_100m", walls_per_100m, {0, 100});
    v("fences_per_100m", fences_per_100m, {0, 100});
    v("hedges_per_100m", hedges_per_100m, {0, 100});
    v("bushes_per_100m", bushes_per_100m, {0, 200});
    v("clutter_per_100m", clutter_per_100m, {0, 200});
    v("building_sections_max", building_sections_max, {1, 10});
    v("parked_cars_per_100m", parked_cars_per_100m, {0, 30});
    v("guard_rails", guard_rails);
    v("median_barrier", median_barrier);
    v("noise_barriers_per_100m", noise_barriers_per_100m, {0, 100});
    v("gantries_per_km", gantries_per_km, {0, 100});
    v("overpasses_per_km", overpasses_per_km, {0, 100});
    v("cross_fences_per_100m", cross_fences_per_100m, {0, 100});
    v("oncoming_per_km", oncoming_per_km, {0, 200});
    v("same_direction_per_km", same_direction_per_km, {0, 200});
    v("lead_vehicle_probability", lead_vehicle_probability, {0, 1});
  }
};

// Procedural route: a street grid (urban, residential) or a road of straights and arcs (highway, country).
struct RouteConfig {
  bool grid = true;
  double block_min = 70, block_max = 140;   // grid street spacing
  double turn_probability = 0.35;           // at each grid intersection
  double turn_radius = 12;
  double straight_min = 150, straight_max = 600;  // non-grid roads
  double arc_radius_min = 150, arc_radius_max = 600;
  double arc_angle_min_deg = 15, arc_angle_max_deg = 90;
  double cruise_speed = 10;        // m/s
  double speed_variation = 0.2;    // relative, slowly varying
  double max_lateral_accel = 2.0;  // m/s^2 in curves
  double accel = 1.5, decel = 2.5; // m/s^2
  double start_speed_max = 0.4;    // the first frame's speed is uniform in [0, this] x cruise_speed
  double stop_probability = 0.25;  // stop at a grid intersection
  double stop_duration_min = 2, stop_duration_max = 6;  // s
  // KITTI trajectories: a car moves along its own floor, so a step that climbs more than this in the
  // vehicle frame (over its pitch) is a height glitch of the GPS/IMU reference, removed before the road
  // is laid (90: keep the heights). Moving steps of 00-07, 09, 10 climb at most 3.1 deg in 99 % of cases;
  // KITTI 08's first 100 frames rise 16.3 m at 0.1 deg of pitch, a tower for the road laid under them.
  double pose_max_climb_deg = 5;

  template <class V>
  void visit(V& v) {
    v("grid", grid);
    v("block_min", block_min, {10, 2000});
    v("block_max", block_max, {10, 2000});
    v("turn_probability", turn_probability, {0, 1});
    v("turn_radius", turn_radius, {3, 200});
    v("straight_min", straight_min, {1, 10000});
    v("straight_max", straight_max, {1, 10000});
    v("arc_radius_min", arc_radius_min, {5, 10000});
    v("arc_radius_max", arc_radius_max, {5, 10000});
    v("arc_angle_min_deg", arc_angle_min_deg, {0, 180});
    v("arc_angle_max_deg", arc_angle_max_deg, {0, 180});
    v("cruise_speed", cruise_speed, {0.5, 40});
    v("speed_variation", speed_variation, {0, 0.9});
    v("max_lateral_accel", max_lateral_accel, {0.1, 10});
    v("accel", accel, {0.1, 10});
    v("start_speed_max", start_speed_max, {0, 1});
    v("decel", decel, {0.1, 10});
    v("stop_probability", stop_probability, {0, 1});
    v("stop_duration_min", stop_duration_min, {0, 60});
    v("stop_duration_max", stop_duration_max, {0, 60});
    v("pose_max_climb_deg", pose_max_climb_deg, {0, 90});
  }
};

struct SimulatorConfig {
  std::string profile = "urban";  // urban | residential | highway | country
  // clean | basic | kitti: a preset of the sensor's and the reference's error keys (simulator/realism.cpp),
  // under any key the file gives explicitly. The default is `kitti`, the worlds as hard as the road; the
  // sensor and reference structs' own defaults are the `basic` level, which load_simulator_config replaces.
  std::string realism = "kitti";
  int frames = 200;
  int seed = 1;
  int threads = 0;                // 0: all cores
  SensorConfig sensor;
  WorldConfig world;
  RouteConfig route;
  ReferenceConfig reference;

  template <class V>
  void visit(V& v) {
    v("profile", profile);
    v("realism", realism);
    v("frames", frames, {1, 1000000});
    v("seed", seed, {0, 2147483647});
    v("threads", threads, {0, 256});
    v.section("sensor", sensor);
    v.section("world", world);
    v.section("route", route);
    v.section("reference", reference);
  }
};

// The preset world and route of a profile (simulator/profiles.cpp, a table of YAML over the struct
// defaults); throws sp::Error on an unknown name.
void apply_profile(const std::string& profile, WorldConfig& world, RouteConfig& route);
bool is_known_profile(const std::string& profile);

// The sensor and reference keys of a realism level (simulator/realism.cpp): clean (exact geometry: no
// noise, no dropouts, no calibration artefacts), basic (the sensor's noise and KITTI's elevation artefact),
// kitti (basic and the measured errors of the real sensor and reference); sp::Error on an unknown name.
void apply_realism(const std::string& level, SensorConfig& sensor, ReferenceConfig& reference);
bool is_known_realism(const std::string& level);

}  // namespace sp
