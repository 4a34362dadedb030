# Ablation of the gate's accelerated prediction (docs/frontend_settings.md#predict_acceleration):
# the prediction is the last motion (constant velocity) whatever the change of the step's length, everything
# else as shipped.
# Use: sp_odom --config configs/ablations/constant_velocity_prediction.yaml [--frontend loam]
gate:
  predict_acceleration: false
