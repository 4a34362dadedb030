find_package(benchmark REQUIRED)
add_executable(bench_simulator bench_simulator.cpp)
target_link_libraries(bench_simulator PRIVATE sp_simulator benchmark::benchmark sp_warnings)
