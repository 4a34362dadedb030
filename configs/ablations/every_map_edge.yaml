# Ablation of the map's edge slope (docs/mapping_settings.md#edge_min_slope_deg): every line of the map's
# edge points is an edge, as in A-LOAM, the flat ones a ring's trace may make included; everything else as shipped.
# Use: sp_odom --config configs/ablations/every_map_edge.yaml [--frontend loam]
mapping:
  edge_min_slope_deg: 0
