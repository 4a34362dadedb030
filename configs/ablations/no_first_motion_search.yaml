# Ablation of the gate's first-motion search (docs/motion_gate.md#the-first-motion-search-at-every-delta):
# a local front-end's first motion refined from its own estimate alone, everything else as shipped.
# Use: sp_odom --frontend loam --config configs/ablations/no_first_motion_search.yaml
hypotheses:
  first_motion_speed: 0
