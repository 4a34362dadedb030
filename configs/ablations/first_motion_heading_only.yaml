# Ablation of the first-motion search's turns (docs/motion_gate.md#the-first-motion-search-at-every-delta):
# guesses along the heading only, everything else as shipped.
# Use: sp_odom --frontend loam --config configs/ablations/first_motion_heading_only.yaml
hypotheses:
  first_motion_yaw_rate_deg: 0
