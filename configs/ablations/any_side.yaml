# Ablation of the map's viewpoint test (docs/mapping_settings.md#same_side): a map plane or line is matched
# whichever side its points were seen from, as in A-LOAM; everything else as shipped.
# Use: sp_odom --config configs/ablations/any_side.yaml [--frontend loam]
mapping:
  same_side: false
