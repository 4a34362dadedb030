# The devkit metric, ATE / RPE, plots and the registration protocol: poses only (no PCL, Ceres or matcher).
sp_module(sp_evaluation
  SOURCES kitti_metric.cpp trajectory_metrics.cpp evaluate.cpp plots.cpp map_plot.cpp registration_protocol.cpp
  DEPS sp_data)
# libpng for the map picture (map_plot.cpp alone).
find_package(PNG REQUIRED)
target_link_libraries(sp_evaluation PRIVATE nlohmann_json::nlohmann_json PNG::PNG)
add_subdirectory(registration)
