find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
sp_module(sp_common
  SOURCES config.cpp kdtree.cpp log.cpp pose.cpp progress.cpp timing.cpp work_share.cpp worker.cpp
  DEPS Eigen3::Eigen)
# nanoflann stays private: only kdtree.cpp includes it.
target_link_libraries(sp_common PRIVATE yaml-cpp spdlog::spdlog nanoflann::nanoflann)
target_link_libraries(sp_common PUBLIC Threads::Threads)
