# A-LOAM + StickyPillars for sp_odom (the default front-end): the keys that differ from configs/aloam.yaml,
# which lists every A-LOAM parameter (features, odometry, mapping) with its default; anything not given here
# keeps that default. Use: sp_odom --config configs/stickypillars.yaml (the same as no config at all).
# Unknown keys and out-of-range values are errors; each run writes its effective config as DIR/NN_config.yaml.

frontend: stickypillars  # stickypillars | loam (A-LOAM frame-to-frame) | cv (constant velocity)

stickypillars:
  weights: ""              # safetensors file; "" = the shipped models/stickypillars.safetensors
  fallback: cv             # when the matcher refuses or disagrees: cv (constant velocity) | loam (A-LOAM step)
  max_prediction_gap_m: 2  # matcher motion farther than this from the constant-velocity prediction: fallback
  max_prediction_gap_deg: 10
  max_acceleration: 8.0    # m/s^2; the kinematic gate: a matcher motion whose translation differs from the last
                           # refined motion by more than max(min_step_change_m, max_acceleration x dt^2) is
                           # refused for constant velocity (0.3 m at delta 1, 2 m at delta 5); 0: off
  min_step_change_m: 0.3   # m, the gate's floor
  ambiguity_gap_m: 0.5     # a pair refused as ambiguous along the road is refitted from the prediction and
  ambiguity_gap_deg: 2.0   # tracked when it stays within these of it (the prior picks the branch); 0: fall back
  mapping_plane_leaf: 0.8  # m; replaces mapping.plane_leaf with this front-end (the paper: 1.0; 0.8 measured better)
  mapping_map_plane_leaf: 0.5  # m; delta 1: the map's plane leaf (mapping.map_plane_leaf; see odometry/stickypillars_front_end.hpp)
  mapping_plane_leaf_skipping: 0.3  # m; ... at frame deltas 2 to mapping_far_skip - 1 (0.4 -> 0.3: t_rel -4 to -29 % at delta 3, 1.4 x the mapping time)
  mapping_plane_leaf_far_skipping: 0.4  # m; ... from mapping_far_skip on (0.3 measured mixed at delta 10)
  mapping_far_skip: 6
  mapping_rounds_per_skip: 1  # mapping.rounds + this per skipped frame (delta 5: 2 + 4 rounds)
  second_guess: true       # pose far from the constant-velocity prediction: the map scores both, refines the better
  second_guess_gap_m: 0.1  # "far": more than this translation ...
  second_guess_gap_deg: 0.3  # ... or this rotation apart
  matcher:                 # the matcher's own parameters: configs/matcher.yaml lists and explains them all
    threads: 0             # OpenMP threads (0: both cores: the two scans, the two graphs)
    keypoints:
      count: 500
      suppression_radius: 0.1
      structure:
        fill_off_ground: false  # the fill keeps the paper's picks on the ground (sp_match's default: true;
                                # odometry/stickypillars_front_end.hpp has why)
    matching:
      min_confidence: 0.1   # paper: 0.6 (see configs/matcher.yaml)
    sinkhorn:
      iterations: 100
    pose:
      estimator: ransac_then_consensus  # RANSAC over the mutual matches; the consensus (matcher/consensus.hpp) where it refuses
      ransac_accept_inliers: 12  # RANSAC's pose only with this many inliers (fewer: the consensus)
      ransac_polish: false  # ... and as RANSAC found it (odometry/stickypillars_front_end.hpp has why)
      final_inlier_distance: 0  # no last refits on the nearest candidates (the map sets the pose after it)
      ground:
        enabled: false      # the pose's ground step: the map sets roll, pitch and z after the front-end anyway
