# StickyPillars matcher with structure key-points (x-y centres of vertical structures, filled with the
# paper's smoothness picks; docs/generalization.md). Every other parameter keeps configs/matcher.yaml's default.
# Use: sp_match A.bin B.bin --config configs/matcher_structure.yaml; training: train.py --config this file.
keypoints:
  selector: structure
  structure:
    fill_off_ground: false   # as the shipped weights were trained: the fill took the paper's picks on the
                             # ground too. At inference the default fill is off the ground (matcher_config.hpp)
    quadratic_ground: false  # as the shipped weights were trained: the key-points 1 m above each scan's plane.
                             # At inference the default is the quadratic ground (matcher_config.hpp)
    ground_grid_spacing: 0   # and no grid over that plane (the default's height field for rolling ground)
