# A program of one's own on the installed StickyPillars odometry (docs/embedding.md):
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-example
cmake_minimum_required(VERSION 3.20)
project(embed_odometry LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)  # Eigen is slow unoptimised
endif()

find_package(StickyPillarsOdometry 0.1 REQUIRED)  # its C++20 and dependencies come with the targets
add_executable(embed_odometry embed_odometry.cpp)
target_link_libraries(embed_odometry PRIVATE sp::pipeline)
target_compile_definitions(embed_odometry PRIVATE SP_EXAMPLE_WEIGHTS="${StickyPillarsOdometry_WEIGHTS}")
