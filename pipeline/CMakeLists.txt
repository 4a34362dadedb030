sp_module(sp_pipeline
  SOURCES motion_model.cpp gating.cpp front_end_factory.cpp odometry_pipeline.cpp
  DEPS sp_mapping)
