# A-LOAM as the tables' baseline: its frame-to-frame step with every measured motion taken as it is and
# A-LOAM's mapping settings at every frame delta (one plane leaf, two rounds), the map's hypotheses kept as a
# rescue. Beside it, `--frontend loam` alone runs the same front-end under the gate and the map StickyPillars
# gets, so that a table shows what the matcher adds. Use: sp_odom --config configs/aloam_baseline.yaml
frontend: loam
gate:
  enabled: false       # no refusal, no second guess (pipeline/motion_gate.hpp)
  predict_acceleration: false  # a stand-in (a degenerate scan) is the last motion, as A-LOAM's
mapping:
  map_plane_leaf: 0    # the map's planes at the scan's leaf
  edge_min_slope_deg: 0  # every map line an edge, a ring's trace too
  plane_max_deviation: 0.2  # A-LOAM's: a neighbourhood across a kerb's step is a plane too
  same_side: false     # a map plane or line matched whichever side its points were seen from
  plane_max_normal_angle_deg: 0  # a map plane matched whatever plane the scan's own points make there
  two_step_ground_deg: 0  # one 6-DoF solve a round
  min_plane_leaf: 0.8  # = plane_leaf: the leaf does not shrink with the step
  rounds_per_skipped_frame: 0
