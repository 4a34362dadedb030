sp_module(sp_mapping
  SOURCES cell_table.cpp cube_map.cpp laser_mapping.cpp point_map.cpp
  DEPS sp_odometry)
# The two initial guesses of the StickyPillars pipeline are refined in parallel (MappingConfig::threads).
target_link_libraries(sp_mapping PRIVATE OpenMP::OpenMP_CXX)
target_compile_definitions(sp_mapping PRIVATE EIGEN_DONT_PARALLELIZE)
