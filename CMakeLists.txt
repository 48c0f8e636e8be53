cmake_minimum_required(VERSION 3.25)
project(midsize VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(MIDSIZE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MIDSIZE_BUILD_TESTS "Build the test suite" ON)
option(MIDSIZE_BUILD_BENCH "Build the benchmarks" ON)
option(MIDSIZE_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(cmake/midsize_options.cmake)

find_package(box2d 2.4 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Protobuf 3.21 REQUIRED)
find_package(Threads REQUIRED)

# Where the shipped config (fields, robot types, matches) lives; the loader
# falls back to it when a match file names a preset.
set(MIDSIZE_CONFIG_DIR "${CMAKE_CURRENT_SOURCE_DIR}/config")

# in layer order (docs/architecture.md): each folder uses only those above it here
add_subdirectory(cli)
add_subdirectory(sim)
add_subdirectory(models)
add_subdirectory(proto)
add_subdirectory(net)
add_subdirectory(web)
add_subdirectory(referee)
add_subdirectory(groundtruth)
add_subdirectory(wire)
add_subdirectory(match)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(replay)
add_subdirectory(agents)
add_subdirectory(experiments)

if(MIDSIZE_BUILD_BENCH AND NOT MIDSIZE_FUZZ)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(MIDSIZE_BUILD_TESTS OR MIDSIZE_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
