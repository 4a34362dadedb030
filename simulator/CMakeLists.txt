sp_module(sp_simulator
  SOURCES sim_config.cpp mesh.cpp route.cpp world.cpp lidar.cpp raycaster.cpp simulator.cpp dataset.cpp
  DEPS sp_data)
target_link_libraries(sp_simulator PRIVATE embree nanoflann::nanoflann OpenMP::OpenMP_CXX)
