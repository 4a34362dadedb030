# Ablation of the gate's first-motion search (docs/motion_gate.md#the-first-motion-search-at-every-delta):
# the first motion refined from the front-end's estimate alone, everything else as shipped.
# Use: sp_odom --config configs/ablations/no_first_motion_search.yaml [--frontend loam]
hypotheses:
  first_motion_speed: 0
