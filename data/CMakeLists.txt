sp_module(sp_data
  SOURCES kitti_io.cpp frames.cpp sequence.cpp rings.cpp scan_stats.cpp
  DEPS sp_common)
