sp_module(sp_data
  SOURCES kitti_io.cpp frames.cpp sequence.cpp rings.cpp scan_stats.cpp dataset_root.cpp elevation_correction.cpp
  DEPS sp_common)
# The embedded default dataset: the simulated KITTI-like set under the build tree (data/dataset_root.hpp).
target_compile_definitions(sp_data PRIVATE SP_DEFAULT_SIM_ROOT="${PROJECT_BINARY_DIR}/sim_kitti")
