sp_module(sp_simulator
  SOURCES profiles.cpp realism.cpp reference_error.cpp mesh.cpp route.cpp road_network.cpp world.cpp world_roads.cpp world_terrain.cpp world_props.cpp world_traffic.cpp lidar.cpp raycaster.cpp simulator.cpp dataset.cpp
  DEPS sp_data)
target_link_libraries(sp_simulator PRIVATE embree nanoflann::nanoflann OpenMP::OpenMP_CXX)
