# Worker tests. test_worker_logic and test_cost_wire need no DDS; the others act as a minimal
# coordinator and start `trajswarm worker` processes, each test on its own DDS domain (210-219).
find_package(GTest REQUIRED)

add_library(trajswarm_worker_test_support STATIC worker_test_support.cpp)
target_include_directories(trajswarm_worker_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajswarm_worker_test_support PUBLIC trajswarm_worker
  trajswarm_dds_test_support)
target_compile_definitions(trajswarm_worker_test_support PUBLIC
  TRAJSWARM_CLI_PATH="$<TARGET_FILE:trajswarm>")

foreach(test_name test_worker_logic test_worker_process test_worker_pair)
  add_executable(${test_name} ${test_name}.cpp)
  target_link_libraries(${test_name} PRIVATE trajswarm_worker_test_support GTest::gtest_main)
  add_dependencies(${test_name} trajswarm)
  add_test(NAME ${test_name} COMMAND ${test_name})
endforeach()
set_tests_properties(test_worker_logic PROPERTIES TIMEOUT 60 LABELS worker)
# Domains: test_worker_process 210, test_worker_pair 211 (worker_throughput defaults to 219).
set_tests_properties(test_worker_process test_worker_pair PROPERTIES TIMEOUT 120 LABELS dds)

# The costs' wire conversions (services/protocol/wire.hpp) that the worker writes with: no DDS.
add_executable(test_cost_wire test_cost_wire.cpp)
target_link_libraries(test_cost_wire PRIVATE trajswarm_protocol GTest::gtest_main)
add_test(NAME worker_cost_wire COMMAND test_cost_wire)
set_tests_properties(worker_cost_wire PROPERTIES TIMEOUT 60 LABELS worker)

# Not a test: measures the evaluations/s of one worker process (see docs/protocol.md, "Worker").
add_executable(worker_throughput worker_throughput.cpp)
target_link_libraries(worker_throughput PRIVATE trajswarm_worker_test_support)
add_dependencies(worker_throughput trajswarm)

# Every test above runs inside the suite-wide loopback guard (cmake/LoopbackGuard.cmake).
trajswarm_guard_dds_tests()
