# The registration benchmarks (Table 1, by displacement) and the pseudo ground truth: the methods under
# test (A-LOAM's step, StickyPillars) and the PCL baselines (ICP, GICP, NDT).
find_package(PCL REQUIRED COMPONENTS common filters features registration kdtree search)
sp_module(sp_registration
  SOURCES registration_method.cpp pcl_registration.cpp registration_bench.cpp displacement_bench.cpp
          pseudo_ground_truth.cpp
  DEPS sp_evaluation sp_odometry sp_matcher_analysis)
target_link_libraries(sp_registration PRIVATE nlohmann_json::nlohmann_json ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
# PCL's include paths only for the one file that needs them (/usr/include is implicit already; listing it
# again breaks libstdc++'s #include_next).
set(SP_PCL_INCLUDES ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM SP_PCL_INCLUDES /usr/include)
set_source_files_properties(pcl_registration.cpp PROPERTIES INCLUDE_DIRECTORIES "${SP_PCL_INCLUDES}"
                            COMPILE_OPTIONS "${PCL_DEFINITIONS}")
