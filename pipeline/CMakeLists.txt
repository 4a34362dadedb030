sp_module(sp_pipeline
  SOURCES motion_gate.cpp odometry_pipeline.cpp run_writer.cpp
  DEPS sp_mapping)
# nlohmann-json stays private: only run_writer.cpp writes JSON.
target_link_libraries(sp_pipeline PRIVATE nlohmann_json::nlohmann_json)
# The front-end's preparation runs beside feature extraction (PipelineConfig::threads).
target_link_libraries(sp_pipeline PRIVATE OpenMP::OpenMP_CXX)
