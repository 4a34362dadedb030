sp_module(sp_mapping
  SOURCES cube_map.cpp laser_mapping.cpp odometry_pipeline.cpp
  DEPS sp_odometry)
