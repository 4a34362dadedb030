include(GoogleTest)
function(sp_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main sp_warnings)
  target_compile_definitions(${name} PRIVATE SP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

sp_test(test_kitti_io sp_data nanoflann::nanoflann)
sp_test(test_sequence sp_data nanoflann::nanoflann)
sp_test(test_simulator sp_simulator nanoflann::nanoflann)
sp_test(test_real_kitti sp_data nanoflann::nanoflann)

# Command-line contracts: a short run succeeds, bad flags fail with a message.
add_test(NAME cli_simulate_short COMMAND sp_simulate --output ${CMAKE_BINARY_DIR}/test_cli_sim --seq 00 --frames 2 --quiet)
add_test(NAME cli_simulate_bad_profile COMMAND sp_simulate --output ${CMAKE_BINARY_DIR}/test_cli_sim --profile moon)
set_tests_properties(cli_simulate_bad_profile PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_scan_stats_bad_file COMMAND sp_scan_stats ${CMAKE_BINARY_DIR}/no_such_scan.bin)
set_tests_properties(cli_scan_stats_bad_file PROPERTIES WILL_FAIL TRUE)
