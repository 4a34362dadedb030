include(GoogleTest)
function(sp_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main sp_warnings)
  target_compile_definitions(${name} PRIVATE SP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

sp_test(test_kdtree sp_common)
sp_test(test_worker sp_common)
sp_test(test_kitti_io sp_data)
sp_test(test_sequence sp_data)
sp_test(test_simulator sp_simulator)
sp_test(test_realism sp_simulator)
sp_test(test_real_kitti sp_data)
sp_test(test_surface_stats sp_data)

# Command-line contracts: a short run succeeds, bad flags fail with a message.
add_test(NAME cli_simulate_short COMMAND sp_simulate --output ${CMAKE_BINARY_DIR}/test_cli_sim --seq 00 --frames 2 --quiet)
add_test(NAME cli_simulate_bad_profile COMMAND sp_simulate --output ${CMAKE_BINARY_DIR}/test_cli_sim --profile moon)
set_tests_properties(cli_simulate_bad_profile PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_pseudo_gt_missing_root COMMAND sp_pseudo_gt ${CMAKE_BINARY_DIR}/no_such_root --seq 00)
set_tests_properties(cli_pseudo_gt_missing_root PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_register_bench_poses_without_displacement COMMAND sp_register_bench --kitti-root ${CMAKE_BINARY_DIR}
         --seqs 00 --selectors structure)
set_tests_properties(cli_register_bench_poses_without_displacement PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_register_bench_elevation_range COMMAND sp_register_bench --kitti-root ${CMAKE_BINARY_DIR}
         --seqs 00 --elevation-correction 5)
# refused for the value, not for the missing dataset
set_tests_properties(cli_register_bench_elevation_range PROPERTIES PASS_REGULAR_EXPRESSION
                     "--elevation-correction: Value 5 not in range")
add_test(NAME cli_scan_stats_bad_file COMMAND sp_scan_stats ${CMAKE_BINARY_DIR}/no_such_scan.bin)
set_tests_properties(cli_scan_stats_bad_file PROPERTIES WILL_FAIL TRUE)
# Each --name names the next scan: two scans, two named columns (a scan after --name is not a name).
add_test(NAME cli_scan_stats_names COMMAND sp_scan_stats
         ${CMAKE_BINARY_DIR}/test_cli_sim/sequences/00/velodyne/000000.bin --name first
         ${CMAKE_BINARY_DIR}/test_cli_sim/sequences/00/velodyne/000001.bin --name second)
set_tests_properties(cli_scan_stats_names PROPERTIES DEPENDS cli_simulate_short
                     PASS_REGULAR_EXPRESSION "[|] statistic [|] first [|] second [|]")
# The registration statistics follow the table, and --range-image writes the picture (a path that cannot
# be written is an error naming it).
add_test(NAME cli_scan_stats_surface_and_range_image COMMAND sp_scan_stats
         ${CMAKE_BINARY_DIR}/test_cli_sim/sequences/00/velodyne/000000.bin --range-image ${CMAKE_BINARY_DIR}/test_cli_sim/range.png)
set_tests_properties(cli_scan_stats_surface_and_range_image PROPERTIES DEPENDS cli_simulate_short
                     PASS_REGULAR_EXPRESSION "road: per-laser height offset")
add_test(NAME cli_scan_stats_range_image_unwritable COMMAND sp_scan_stats
         ${CMAKE_BINARY_DIR}/test_cli_sim/sequences/00/velodyne/000000.bin --range-image ${CMAKE_BINARY_DIR}/no_such_dir/range.png)
set_tests_properties(cli_scan_stats_range_image_unwritable PROPERTIES DEPENDS cli_simulate_short
                     PASS_REGULAR_EXPRESSION "error: .*no_such_dir/range.png")
add_test(NAME cli_simulate_bad_realism COMMAND sp_simulate --output ${CMAKE_BINARY_DIR}/test_cli_sim_bad --realism moon)
set_tests_properties(cli_simulate_bad_realism PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_scan_stats_more_names_than_scans COMMAND sp_scan_stats
         ${CMAKE_BINARY_DIR}/test_cli_sim/sequences/00/velodyne/000000.bin --name first --name second)
set_tests_properties(cli_scan_stats_more_names_than_scans PROPERTIES DEPENDS cli_simulate_short
                     PASS_REGULAR_EXPRESSION "error: 2 --name values for 1 scans")
# A-LOAM (odometry/, mapping/): the factor test evaluates Ceres cost functions directly.
find_package(Ceres REQUIRED)
sp_test(test_loam_features sp_odometry)
sp_test(test_loam_factors sp_odometry Ceres::ceres)
sp_test(test_loam_odometry sp_pipeline sp_simulator)
sp_test(test_loam_mapping sp_mapping sp_simulator)
sp_test(test_loam_pipeline sp_pipeline sp_simulator)
target_compile_definitions(test_loam_pipeline PRIVATE SP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sp_test(test_motion_gate sp_pipeline)
target_compile_definitions(test_motion_gate PRIVATE SP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sp_test(test_run_writer sp_pipeline nlohmann_json::nlohmann_json)
sp_test(test_loam_cli sp_simulator)
target_compile_definitions(test_loam_cli PRIVATE SP_ODOM_BIN="$<TARGET_FILE:sp_odom>")
add_dependencies(test_loam_cli sp_odom)

# The map, the scans and TUM poses through sp_odom; point-cloud files (data/cloud_file.hpp).
sp_test(test_map_output sp_cloud_file sp_mapping sp_simulator)
target_compile_definitions(test_map_output PRIVATE SP_ODOM_BIN="$<TARGET_FILE:sp_odom>" SP_EVAL_BIN="$<TARGET_FILE:sp_eval>")
add_dependencies(test_map_output sp_odom sp_eval)

# Evaluation (evaluation/, sp_eval).
sp_test(test_eval sp_evaluation nlohmann_json::nlohmann_json)
target_compile_definitions(test_eval PRIVATE SP_EVAL_BIN="$<TARGET_FILE:sp_eval>")
add_dependencies(test_eval sp_eval)
sp_test(test_registration sp_registration sp_simulator)
add_test(NAME pseudo_gt_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_pseudo_gt_cli.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME realism_ablation_levels COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_realism_ablation.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME step_bias_script COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_step_bias.sh ${PROJECT_SOURCE_DIR})
add_test(NAME offset_sweep_script COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_offset_sweep.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME experiments_runner COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_experiments.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})

# StickyPillars matcher (matcher/, sp_match).
sp_test(test_matcher_keypoints sp_matcher sp_odometry sp_simulator)
sp_test(test_matcher_sinkhorn sp_matcher)
sp_test(test_matcher_pose sp_matcher)
sp_test(test_matcher_consensus sp_matcher)
sp_test(test_matcher_ground sp_matcher)
sp_test(test_matcher_model sp_matcher)
sp_test(test_matcher_end_to_end sp_matcher sp_simulator nlohmann_json::nlohmann_json)
target_compile_definitions(test_matcher_end_to_end PRIVATE SP_MATCH_BIN="$<TARGET_FILE:sp_match>"
                                                           SP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_matcher_end_to_end sp_match)

# Reliability: interruption, determinism, degenerate scans and mismatches through sp_odom.
sp_test(test_reliability sp_matcher sp_simulator nlohmann_json::nlohmann_json)
target_compile_definitions(test_reliability PRIVATE SP_ODOM_BIN="$<TARGET_FILE:sp_odom>")
add_dependencies(test_reliability sp_odom)
# What the fuzzers (tests/fuzz/) found, as regression tests.
sp_test(test_fuzz_regressions sp_matcher sp_odometry)

# Install and embedding (issue: the installable library): cmake --install into a temporary prefix, the
# example built against it with find_package and with pkg-config, its poses against sp_odom's, the Python
# module imported from the prefix. Needs the whole build (cmake --install installs every built target).
add_test(NAME install_and_embed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:sp_simulate> $<TARGET_FILE:sp_odom>)
set_tests_properties(install_and_embed PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1")
