# Ablation of the ranking of a widened frame's guesses on their common points
# (docs/frontend_settings.md#rank_on_common_points): ranked by the truncated cost over all points instead,
# everything else as shipped (the first motion stays on its common points).
# Use: sp_odom --config configs/ablations/rank_on_cost.yaml [--frontend loam]
hypotheses:
  rank_on_common_points: false
