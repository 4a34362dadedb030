# The devkit metric, ATE / RPE, plots and the registration protocol: poses only (no PCL, Ceres or matcher).
sp_module(sp_evaluation
  SOURCES kitti_metric.cpp trajectory_metrics.cpp evaluate.cpp plots.cpp registration_protocol.cpp
  DEPS sp_data)
target_link_libraries(sp_evaluation PRIVATE nlohmann_json::nlohmann_json)
add_subdirectory(registration)
