find_package(Ceres REQUIRED)
sp_module(sp_odometry
  SOURCES voxel_filter.cpp ring_index.cpp feature_extraction.cpp pose_problem.cpp laser_odometry.cpp
          constant_velocity.cpp front_end.cpp stickypillars_front_end.cpp
          front_end_factory.cpp
  DEPS sp_data sp_matcher)
# Ceres stays private: only pose_problem.cpp includes it.
target_link_libraries(sp_odometry PRIVATE Ceres::ceres)
