find_package(spdlog REQUIRED)
sp_module(sp_common
  SOURCES config.cpp kdtree.cpp log.cpp pose.cpp progress.cpp timing.cpp
  DEPS Eigen3::Eigen)
# nanoflann stays private: only kdtree.cpp includes it.
target_link_libraries(sp_common PRIVATE yaml-cpp spdlog::spdlog nanoflann::nanoflann)
