sp_module(sp_data
  SOURCES kitti_io.cpp frames.cpp sequence.cpp rings.cpp scan_stats.cpp surface_stats.cpp dataset_root.cpp elevation_correction.cpp
  DEPS sp_common)
# The embedded default dataset: the simulated KITTI-like set under the build tree (data/dataset_root.hpp).
target_compile_definitions(sp_data PRIVATE SP_DEFAULT_SIM_ROOT="${PROJECT_BINARY_DIR}/sim_kitti")
# Point-cloud files (PCD, PLY) for viewers: a library of its own so that PCL's io (and VTK behind it) reaches
# only the tools that write or read such files, not the embeddable odometry libraries.
find_package(PCL REQUIRED COMPONENTS common io)
sp_module(sp_cloud_file SOURCES cloud_file.cpp DEPS sp_common)
target_link_libraries(sp_cloud_file PRIVATE ${PCL_LIBRARIES})
set(SP_PCL_IO_INCLUDES ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM SP_PCL_IO_INCLUDES /usr/include)  # implicit already; listing it breaks #include_next
set_source_files_properties(cloud_file.cpp PROPERTIES INCLUDE_DIRECTORIES "${SP_PCL_IO_INCLUDES}"
                            COMPILE_OPTIONS "${PCL_DEFINITIONS}")
