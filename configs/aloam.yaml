# A-LOAM (features, frame-to-frame odometry, scan-to-map mapping) for sp_odom: every parameter with its
# default, A-LOAM's KITTI / HDL-64E values (../shared/reference/aloam.md). Use: sp_odom --config configs/aloam.yaml
# Unknown keys and out-of-range values are errors; each run writes its effective config as DIR/NN_config.yaml.

dataset:
  kitti_root: ""       # dataset root (sequences/, poses/); --kitti-root wins, then this, then $SP_KITTI_ROOT,
                       # then the simulated default below
  sim_cache_dir: ""    # where the simulated default is generated when missing ("" : BUILD/sim_kitti)
  sim_frames: 500      # frames of a generated sequence (profile by id: 00/07 urban, 01 highway, ...)
  sim_seed: 1          # as sp_simulate --dataset --seed

frontend: loam         # loam (A-LOAM frame-to-frame) | cv (constant velocity, F-LOAM style) | stickypillars (configs/stickypillars.yaml)
min_feature_points: 100  # fewer less-sharp + less-flat points: degenerate scan, pose predicted, warning counted
elevation_correction_deg: 0.205  # not A-LOAM: KITTI's HDL-64E reports points too low by this elevation (IMLS-SLAM,
                       # KISS-ICP); every scan is corrected first (data/elevation_correction.hpp). 0: another sensor
threads: 2             # 2: the next scan's features and match beside this scan's mapping (frame pipelining; 1: in turn)

features:              # scan registration (section 1)
  minimum_range: 5     # m, KITTI launch value (the code default is 0.1)
  maximum_range: 1000  # m; not A-LOAM: farther points are corrupt (HDL-64E reaches 120 m)
  ring_method: azimuth # azimuth: KITTI's ring-by-ring storage | vertical_angle: A-LOAM's formula below
  max_ring: 50         # rings 0..50 of 64 are used
  curvature_half_window: 5   # c over 5 neighbours each side
  sectors: 6
  sharp_per_sector: 2
  less_sharp_per_sector: 20  # including the sharp ones
  flat_per_sector: 4
  curvature_threshold: 0.1
  suppression_half_window: 5
  suppression_gap_sq: 0.05   # m^2
  less_flat_leaf: 0.2        # m, voxel leaf per ring
  vertical_angle:            # HDL-64E formula, used with ring_method: vertical_angle
    top_deg: 2
    block_split_deg: -8.83
    bottom_deg: -24.33
    upper_rings_per_deg: 3
    lower_rings_per_deg: 2
    upper_rings: 32

odometry:              # laserOdometry (section 2)
  association_rounds: 2
  max_neighbour_dist_sq: 25  # m^2
  nearby_rings: 2.5
  min_correspondences: 10    # fewer: warning, the solve still runs
  solver:
    max_iterations: 4        # Ceres DENSE_QR, EigenQuaternionManifold
    huber_delta: 0.1

mapping:               # laserMapping (section 3); every frame is mapped
  line_leaf: 0.4       # m
  plane_leaf: 0.8      # m, A-LOAM's KITTI value; the StickyPillars paper uses 1.0
  map_plane_leaf: 0.5  # m; beyond A-LOAM: the map's plane voxels at a finer leaf than the scan's residuals (0: plane_leaf)
  min_plane_leaf: 0.3  # m; at a step of D frames both plane leaves / D, down to this (plane_leaf: A-LOAM's at every delta)
  rounds: 2
  rounds_per_skipped_frame: 1  # beyond A-LOAM: this many more rounds a skipped frame (0: A-LOAM's rounds at every delta)
  converged_translation: 0.001  # m; not A-LOAM: the rounds end once one moves the pose less than this ...
  converged_rotation_deg: 0.01  # ... and this (0 translation: every round runs)
  reassociate_distance: 0.003   # m; not A-LOAM: a point moved less than this since its association keeps it (0: never)
  neighbours: 5
  max_neighbour_dist_sq: 1   # m^2, the farthest of the 5 neighbours
  edge_eigen_ratio: 3
  edge_half_length: 0.1      # m
  edge_min_slope_deg: 30     # not A-LOAM: a flatter map line may be a ring's trace, which moves with the sensor (0: every line)
  plane_max_deviation: 0.05  # m; not A-LOAM (0.2): 2.5 x the sensor's 2 cm noise; a neighbourhood across a step is no plane
  plane_min_spread: 0.05     # not A-LOAM: nearly collinear neighbours (middle / largest eigenvalue below it) fit no plane
  same_side: true            # not A-LOAM: a map plane / line matched only where its points were seen from the scan's side (unless that leaves a direction unobserved)
  plane_max_normal_angle_deg: 20  # not A-LOAM: a map plane matched only within this of the plane the scan's own points make there (0: no test)
  two_step_ground_deg: 10    # not A-LOAM: LeGO-LOAM's two steps a fine round: tilt and height from the planes within this of the sensor's up axis, then heading and position from all (0: one 6-DoF solve)
  min_map_edges: 10
  min_map_planes: 50
  observability_lever: 10    # m; rotation columns of J'J divided by it (a typical range)
  min_observability: 0.02    # eigenvalue of the planes' J'J / rows below it: geometry-degenerate scan (warned)
  min_fit_ratio: 0.5         # matched fraction below 0.5 x the recent one: poor fit to the map (warned)
  fit_smoothing: 0.1         # weight of a new frame in the recent matched fraction
  score_truncation: 0.1      # m; truncated cost that ranks two initial guesses (StickyPillars' second guess)
  threads: 2                 # the guesses refined in parallel (1: in turn; the same result)
  preselect_guesses: true    # several guesses, no wider basin: each scored at its start, the best alone refined
  basin_rounds: 6            # wider basin for an uncertain guess: coarse rounds before the fine ones (0: none)
  basin_max_neighbour_dist_sq: 25  # m^2; the first coarse round's radius (5 m), shrinking to max_neighbour_dist_sq
  basin_huber_delta: 0.1     # m; the coarse rounds' Huber scale (A-LOAM's; the fine rounds: solver.huber_delta)
  basin_leaf: 0.8            # m; the coarse rounds' edge and planar points at this leaf (0: the fine leaves)
  coarse_to_fine: true       # not A-LOAM: with a finer plane_leaf, rounds on the basin_leaf points first, then the fine ones
  coarse_converged_translation: 0.01  # m; those coarse rounds hand over once one moves the pose less than this ...
  coarse_converged_rotation_deg: 0.1  # ... and this
  solver:
    max_iterations: 4
    huber_delta: 0.05  # not A-LOAM (0.1): 2.5 x the sensor's 2 cm noise; larger residuals pull linearly
  grid:                # 21 x 21 x 11 cubes of 50 m, origin cube (10, 10, 5)
    cube_size: 50
    width: 21
    height: 21
    depth: 11
    centre_width: 10
    centre_height: 10
    centre_depth: 5
    shift_margin: 3
    search_half_width: 2     # matching neighbourhood 5 x 5 x 3
    search_half_height: 2
    search_half_depth: 1
    max_points: 500000       # map bound (16 B a point, ~74 more for the voxel sets, search cells and viewpoints): the farthest cubes are emptied first; 0: none (A-LOAM)
    voxel_update: first      # first: a voxel keeps its first point (KISS-ICP) | centroid: A-LOAM's re-filtered cubes

gate:                  # the motion gate: every decision against the prediction (beyond A-LOAM;
                       # pipeline/motion_gate.hpp), the same for every front-end; dt = frame_period_s x frame delta
  enabled: true        # false: every measured motion taken as it is (no refusal, no second guess, no refit)
  frame_period_s: 0.1  # s between two frames of the sequence (KITTI: 10 Hz)
  max_acceleration: 8.0  # m/s^2: a motion changes by at most this x dt^2 in a step (beyond: held to the prediction);
                       # zero motion is a guess only when the car could stop within the step and within the
                       # map's fine basin (braking distance v^2 / (2 x this))
  noise_m: 0.1         # the estimates' noise: beyond it the map scores the prediction beside (second guess) ...
  noise_deg: 0.5
  deviation_sigmas: 3  # ... beyond this x max(noise, the learnt RMS deviation of the refined motions) the frame is
                       # uncertain: all guesses widened (KISS-ICP's adaptive threshold)
  predict_acceleration: true # the prediction keeps the last change of the step's length beyond the deviation bound
                       # (constant acceleration; false: constant velocity)

hypotheses:            # the guesses the map decides among when the gate widens a frame or rescues a poor fit
  enabled: true        # false: the front-end's pose alone (plus the gate's second guess)
  constant_translation: true # guess: the last translation without its rotation (a turn's end)
  constant_acceleration: true # guesses where the front-end measured nothing: the length changed as over the last two motions, and along the heading
  zero_motion: true          # guess: the last pose (a stop)
  first_motion_speed: 25.0   # m/s; the first motion also from guesses along the heading up to this x the step time (0: none; with the gate)
  first_motion_yaw_rate_deg: 45.0  # deg/s; ... turning at up to this x the step time, within gate.max_acceleration laterally
  duplicate_gap_m: 0.02      # guesses closer than this to an earlier one are dropped
  duplicate_gap_deg: 0.1
  rank_on_common_points: true  # a widened frame's guesses ranked on the points both match, not on the cost over all (which favours a shorter motion)
