add_executable(sp_simulate sp_simulate.cpp)
target_link_libraries(sp_simulate PRIVATE sp_simulator CLI11::CLI11 sp_warnings)
add_executable(sp_scan_stats sp_scan_stats.cpp)
target_link_libraries(sp_scan_stats PRIVATE sp_data CLI11::CLI11 sp_warnings)
add_executable(sp_odom sp_odom.cpp)
target_link_libraries(sp_odom PRIVATE sp_mapping sp_simulator CLI11::CLI11 sp_warnings)
# Where sp_odom generates its default simulated sequence when no KITTI root is given.
target_compile_definitions(sp_odom PRIVATE SP_DEFAULT_SIM_ROOT="${PROJECT_BINARY_DIR}/sim_kitti")
