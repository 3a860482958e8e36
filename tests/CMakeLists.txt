find_package(GTest REQUIRED)

# Every tests/unit/test_*.cpp is its own test executable, registered with ctest.
file(GLOB TRAJSWARM_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)

# Tests that compare against an independent oracle (KDL) link it; only tests and benchmarks do.
find_library(OROCOS_KDL_LIBRARY orocos-kdl REQUIRED)
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_package(fcl REQUIRED)

foreach(test_source ${TRAJSWARM_UNIT_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE trajswarm_service_core trajswarm_core GTest::gtest_main Threads::Threads
    fcl ${OROCOS_KDL_LIBRARY} ${KDL_PARSER_LIBRARY} urdfdom::urdfdom_model nlohmann_json::nlohmann_json)
  target_compile_definitions(${test_name} PRIVATE
    TRAJSWARM_CLI_PATH="$<TARGET_FILE:trajswarm>")
  add_test(NAME ${test_name} COMMAND ${test_name})
  set_tests_properties(${test_name} PROPERTIES TIMEOUT 300)
endforeach()

# Shell-level tests of the command-line tool.
file(GLOB TRAJSWARM_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(test_script ${TRAJSWARM_CLI_TESTS})
  get_filename_component(test_name ${test_script} NAME_WE)
  add_test(NAME cli_${test_name} COMMAND bash ${test_script} $<TARGET_FILE:trajswarm>
    ${TRAJSWARM_DEPLOY_DIR})
  set_tests_properties(cli_${test_name} PROPERTIES TIMEOUT 300)
endforeach()

# The command line's --cpus parsing and pinning, built from its source (the CLI is no library).
add_executable(test_cpu_affinity cli/test_cpu_affinity.cpp
  ${PROJECT_SOURCE_DIR}/services/cli/cpu_affinity.cpp)
target_include_directories(test_cpu_affinity PRIVATE ${PROJECT_SOURCE_DIR}/services/cli
  ${PROJECT_SOURCE_DIR}/common/include)
target_link_libraries(test_cpu_affinity PRIVATE GTest::gtest_main Threads::Threads)
add_test(NAME test_cpu_affinity COMMAND test_cpu_affinity)
set_tests_properties(test_cpu_affinity PROPERTIES TIMEOUT 60)

if(TRAJSWARM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Issue 14's suite: every scenario (shipped and deploy/scenarios/suite/) with GA, PSO and SA,
# seeds 1-3, each result checked by tests/support/check_trajectory.py (its own FK, limits and
# distances); fails unless every feasible result is confirmed, 95% are feasible, and the exported
# time is the cost's (median ratio <= 1.03, max <= 1.10). About 400 s of CPU on 2 processes.
add_test(NAME suite_trajectory_truth
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/run_suite.py $<TARGET_FILE:trajswarm>
    ${TRAJSWARM_DEPLOY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/suite_runs --jobs 2
    --table ${CMAKE_CURRENT_BINARY_DIR}/suite_runs/table.md)
set_tests_properties(suite_trajectory_truth PROPERTIES TIMEOUT 1500 PROCESSORS 2)

# The independent checker itself must catch what it claims to (a damaged trajectory.csv).
add_test(NAME test_check_trajectory
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/test_check_trajectory.sh $<TARGET_FILE:trajswarm>
    ${TRAJSWARM_DEPLOY_DIR})
set_tests_properties(test_check_trajectory PROPERTIES TIMEOUT 300)

# The architecture as the build should keep it: each core folder includes only the folders below
# it, third-party headers only where their concern is, no include cycle, no source over 600 lines.
add_test(NAME layering
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/check_layering.py ${PROJECT_SOURCE_DIR})

# The reduced demo starts DDS processes (domain 231) and plans nine requests.
if(TEST cli_test_demo)
  set_tests_properties(cli_test_demo PROPERTIES LABELS dds TIMEOUT 600)
endif()

# Every test above runs inside the suite-wide loopback guard (cmake/LoopbackGuard.cmake).
trajswarm_guard_dds_tests()
