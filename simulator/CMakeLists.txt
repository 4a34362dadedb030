sp_module(sp_simulator
  SOURCES sim_config.cpp mesh.cpp route.cpp world.cpp lidar.cpp raycaster.cpp simulator.cpp dataset.cpp
  DEPS sp_data)
target_link_libraries(sp_simulator PRIVATE embree nanoflann::nanoflann OpenMP::OpenMP_CXX)
# The embedded default dataset: generated on demand in the build tree.
target_compile_definitions(sp_simulator PRIVATE SP_DEFAULT_SIM_ROOT="${PROJECT_BINARY_DIR}/sim_kitti")
