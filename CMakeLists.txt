cmake_minimum_required(VERSION 3.16)
project(trajswarm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TRAJSWARM_BUILD_TESTS "Build unit and integration tests" ON)
option(TRAJSWARM_BUILD_BENCHMARKS "Build benchmarks (needs KDL, pagmo2, Google Benchmark)" ON)

add_compile_options(-Wall -Wextra -Werror)

# libFuzzer targets (tests/fuzz, tests/fuzz/run_fuzzers.sh): clang only; every library is built
# with the fuzzer's coverage and AddressSanitizer, so use a build directory of its own.
option(TRAJSWARM_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(TRAJSWARM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TRAJSWARM_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address)
endif()

# Where the shipped robot models and scenarios live; baked in as defaults for the CLI and tests.
set(TRAJSWARM_DEPLOY_DIR "${CMAKE_CURRENT_SOURCE_DIR}/deploy")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(fcl REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(common)
add_subdirectory(services)

# DDS transport of the distributed planner (Fast DDS 2.9, packaged as fastrtps).
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
add_subdirectory(idl)
add_subdirectory(common/dds)
add_subdirectory(workers)
# The template client app that users copy (only the generated IDL types and Fast DDS).
add_subdirectory(services/examples)

if(TRAJSWARM_BUILD_TESTS)
  enable_testing()
  # trajswarm_guard_dds_tests(): makes a directory's tests require the loopback-guard fixture.
  include(cmake/LoopbackGuard.cmake)
  add_subdirectory(tests/loopback_guard)
  add_subdirectory(tests)
  add_subdirectory(tests/dds)
  add_subdirectory(tests/lan)
  add_subdirectory(tests/coordinator)
  add_subdirectory(tests/worker)
  add_subdirectory(tests/examples)
  add_subdirectory(tests/hostile)
  add_subdirectory(tests/security)
  add_subdirectory(tests/fuzz)
endif()
