# libFuzzer targets (SP_BUILD_FUZZERS=ON, clang only): one per parser of outside data. The libraries are
# compiled with -fsanitize=fuzzer-no-link,address,undefined by the top-level CMakeLists; scripts/fuzz.sh
# runs them on the committed seed corpora in tests/fuzz/corpus/<target>.
function(sp_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} sp_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

sp_fuzzer(fuzz_velodyne_bin sp_data)
sp_fuzzer(fuzz_calib sp_data)
sp_fuzzer(fuzz_times sp_data)
sp_fuzzer(fuzz_poses sp_data)
sp_fuzzer(fuzz_weights sp_matcher)
# Only the config structs' header templates are used: the include root and Eigen, no odometry code.
sp_fuzzer(fuzz_config sp_common Eigen3::Eigen nanoflann::nanoflann)
target_include_directories(fuzz_config PRIVATE ${PROJECT_SOURCE_DIR})
