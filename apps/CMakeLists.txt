add_executable(sp_simulate sp_simulate.cpp)
target_link_libraries(sp_simulate PRIVATE sp_simulator CLI11::CLI11 sp_warnings)
add_executable(sp_scan_stats sp_scan_stats.cpp)
target_link_libraries(sp_scan_stats PRIVATE sp_data CLI11::CLI11 sp_warnings)
