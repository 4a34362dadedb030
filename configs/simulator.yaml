# Simulator defaults (the urban profile). sp_simulate --config configs/simulator.yaml
# 'profile' picks the world/route preset (urban | residential | highway | country); any world/route
# key given here overrides the preset. Every key with its value: sp_simulate --print-config --profile urban
profile: urban
# clean | basic | kitti: the preset of the sensor's error keys and of the reference section (simulator/realism.cpp,
# docs/realism.md). They are left out here so that the level decides; a key given here overrides it.
# See a level's values: sp_simulate --print-config --realism kitti
realism: kitti
frames: 200
seed: 1
threads: 0
sensor:
  columns: 2016
  upper_top_deg: 2
  upper_bottom_deg: -8.33
  lower_top_deg: -8.87
  lower_bottom_deg: -24.87
  mount_height: 1.73
  min_range: 1
  max_range: 120
  detection_reference: 1.1
  detection_softness: 0.25
  # The car's own shadow (ego_half_width, ego_hood_*, ego_trunk_*, ego_occluders_deg) is set by the level too.
  rate_hz: 10
  motion_distortion: false
  mixed_pixel_jump: 1         # a depth edge for mixed_pixel_probability (set by realism): a jump of more (m)
  unit_seed: 1                # which sensor unit: its per-laser calibration errors (laser_height_error, by realism)
world:
  lane_width: 3.5
  lanes_same: 1
  lanes_opposite: 1
  ego_lane: 0
  parking_width: 2.3
  median_width: 0
  shoulder_width: 0
  sidewalk_width: 3
  verge_width: 1.5
  curb_height: 0.15
  road_crown: 0.02
  corridor_width: 60
  terrain_roughness: 0.4
  max_slope: 0.03
  building_density: 0.85
  building_setback_min: 1
  building_setback_max: 6
  building_width_min: 10
  building_width_max: 30
  building_depth_min: 8
  building_depth_max: 16
  building_height_min: 7
  building_height_max: 22
  building_gap_min: 0
  building_gap_max: 8
  balcony_probability: 0.3
  trees_per_100m: 5
  forest_density: 0
  poles_per_100m: 3
  signs_per_100m: 1.5
  walls_per_100m: 1
  fences_per_100m: 1
  hedges_per_100m: 0.5
  bushes_per_100m: 6
  clutter_per_100m: 4
  building_sections_max: 3
  parked_cars_per_100m: 5
  guard_rails: false
  median_barrier: false
  noise_barriers_per_100m: 0
  gantries_per_km: 0
  overpasses_per_km: 0
  cross_fences_per_100m: 0
  oncoming_per_km: 10
  same_direction_per_km: 3
  lead_vehicle_probability: 0.5
route:
  grid: true
  block_min: 70
  block_max: 140
  turn_probability: 0.35
  turn_radius: 12
  straight_min: 150
  straight_max: 600
  arc_radius_min: 150
  arc_radius_max: 600
  arc_angle_min_deg: 15
  arc_angle_max_deg: 90
  cruise_speed: 10
  speed_variation: 0.2
  max_lateral_accel: 2
  accel: 1.5
  start_speed_max: 0.4
  decel: 2.5
  stop_probability: 0.25
  stop_duration_min: 2
  stop_duration_max: 6
  pose_max_climb_deg: 5       # KITTI trajectories: a step climbing more in the vehicle frame is a height glitch (90: keep)
