# Ablation of the map's plane test (docs/mapping_settings.md#plane_max_deviation): A-LOAM's 0.2 m, so that a
# neighbourhood across a step (a kerb, the foot of a wall or a car) is a plane too; everything else as shipped.
# Use: sp_odom --config configs/ablations/aloam_plane_deviation.yaml [--frontend loam]
mapping:
  plane_max_deviation: 0.2
