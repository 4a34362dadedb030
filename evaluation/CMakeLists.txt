sp_module(sp_evaluation
  SOURCES kitti_metric.cpp trajectory_metrics.cpp evaluate.cpp plots.cpp registration_protocol.cpp
  DEPS sp_data)
target_link_libraries(sp_evaluation PRIVATE nlohmann_json::nlohmann_json)
