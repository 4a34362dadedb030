# Ablation of the map's two-step solve (docs/mapping_settings.md#two_step_ground_deg): each fine round
# solves the six degrees of freedom at once on every match, as A-LOAM; everything else as shipped.
# Use: sp_odom --config configs/ablations/one_solve.yaml [--frontend loam]
mapping:
  two_step_ground_deg: 0
