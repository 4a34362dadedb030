# A-LOAM + StickyPillars for sp_odom (the default front-end): the keys that differ from configs/aloam.yaml,
# which lists every A-LOAM parameter (features, odometry, mapping) with its default; anything not given here
# keeps that default. Use: sp_odom --config configs/stickypillars.yaml (the same as no config at all).
# Unknown keys and out-of-range values are errors; each run writes its effective config as DIR/NN_config.yaml.

frontend: stickypillars  # stickypillars | loam (A-LOAM frame-to-frame) | cv (constant velocity)

stickypillars:
  weights: ""              # safetensors file; "" = the shipped models/stickypillars.safetensors
  fallback: cv             # when the matcher refuses: cv (the gate's prediction alone) | loam (the A-LOAM step's
                           # motion offered to the map beside it)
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
