cmake_minimum_required(VERSION 3.20)
# C is declared because Debian's PCL config drags in VTK, which needs MPI's C target.
project(StickyPillarsOdometry VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SP_BUILD_TESTS "Build the unit tests" ON)
option(SP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SP_BUILD_TESTS)
  enable_testing()  # before any add_subdirectory: modules such as training/ register tests of their own
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nanoflann REQUIRED)
find_package(embree 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Warnings for our own code only (applied per target through sp_warnings).
add_library(sp_warnings INTERFACE)
target_compile_options(sp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter
                                             $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(SP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting malloc's 16-byte alignment under ASan (__SANITIZE_ADDRESS__) and switches to its
  # handmade allocator, which keeps the original pointer just before each block. Debian's PCL and Ceres are
  # not instrumented and allocate with plain malloc, so a PCL cloud freed in our code read 8 bytes before
  # its block (ASan: heap-buffer-overflow in test_registration). ASan's malloc is 16-byte aligned on x86-64;
  # keep the libraries' ABI.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# libFuzzer targets for every parser of outside data (tests/fuzz/, scripts/fuzz.sh). Needs clang
# (CC=clang CXX=clang++, Debian's clang and libclang-rt-14-dev); every library is instrumented for coverage
# and built with ASan + UBSan, undefined behaviour aborting so that the fuzzer records it.
option(SP_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
if(SP_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SP_BUILD_FUZZERS needs clang: cmake -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every module is one static library; includes are rooted at the repository.
function(sp_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${M_DEPS} PRIVATE sp_warnings)
endfunction()

add_subdirectory(common)
add_subdirectory(data)
add_subdirectory(simulator)
add_subdirectory(matcher)
add_subdirectory(odometry)
add_subdirectory(mapping)
add_subdirectory(pipeline)
add_subdirectory(evaluation)
add_subdirectory(apps)
option(SP_BUILD_PYTHON "Build the Python training module (needs pybind11-dev, python3-dev)" ON)
if(SP_BUILD_PYTHON)
  add_subdirectory(training)
endif()

if(SP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SP_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()
if(SP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
