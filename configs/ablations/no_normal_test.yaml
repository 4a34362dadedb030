# Ablation of the map's normal test (docs/mapping_settings.md#plane_max_normal_angle_deg): a map plane is
# matched whatever plane the scan's own points make there; everything else as shipped.
# Use: sp_odom --config configs/ablations/no_normal_test.yaml [--frontend loam]
mapping:
  plane_max_normal_angle_deg: 0
