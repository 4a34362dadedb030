find_package(spdlog REQUIRED)
sp_module(sp_common
  SOURCES config.cpp log.cpp pose.cpp progress.cpp timing.cpp
  DEPS Eigen3::Eigen)
target_link_libraries(sp_common PRIVATE yaml-cpp spdlog::spdlog)
