# Ablation of the speed-change and turn's-end guesses where the front-end measured nothing
# (docs/motion_gate.md#deltas-10-20-over-several-first-frames): a refused or held frame is refined from
# constant velocity, its translation without the turn and zero motion alone, everything else as shipped.
# Use: sp_odom --config configs/ablations/no_constant_acceleration.yaml [--frontend loam]
hypotheses:
  constant_acceleration: false
