# DDS tests: each uses its own domain id (201-207) so that they can run in parallel.
find_package(GTest REQUIRED)

# The coordinator/worker exchange, the /proc socket audit and child processes, shared by the tests,
# dds_peer and the worker tests.
add_library(trajswarm_dds_test_support STATIC exchange.cpp socket_audit.cpp child_process.cpp)
target_include_directories(trajswarm_dds_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajswarm_dds_test_support PUBLIC trajswarm_dds Threads::Threads)

add_executable(dds_peer dds_peer.cpp)
target_link_libraries(dds_peer PRIVATE trajswarm_dds_test_support)

set(TRAJSWARM_DDS_TEST_DEFINITIONS
  TRAJSWARM_DEPLOY_DIR="${CMAKE_SOURCE_DIR}/deploy"
  TRAJSWARM_DDS_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  TRAJSWARM_DDS_PEER_PATH="$<TARGET_FILE:dds_peer>")

foreach(test_name test_dds_round_trip test_dds_profile_guard test_dds_endpoints)
  add_executable(${test_name} ${test_name}.cpp)
  target_link_libraries(${test_name} PRIVATE trajswarm_dds_test_support GTest::gtest_main)
  target_compile_definitions(${test_name} PRIVATE ${TRAJSWARM_DDS_TEST_DEFINITIONS})
  add_dependencies(${test_name} dds_peer)
endforeach()
# The profile guard's LAN cases share its executable (and fixture, profile_guard_fixture.hpp).
target_sources(test_dds_profile_guard PRIVATE test_dds_profile_guard_lan.cpp)

add_test(NAME dds_round_trip COMMAND test_dds_round_trip)
add_test(NAME dds_profile_guard COMMAND test_dds_profile_guard)
add_test(NAME dds_endpoints COMMAND test_dds_endpoints)
# The coordinator's doorbell: header-only, no DDS traffic.
add_executable(test_doorbell test_doorbell.cpp)
target_link_libraries(test_doorbell PRIVATE trajswarm_dds GTest::gtest_main Threads::Threads)
add_test(NAME dds_doorbell COMMAND test_doorbell)
set_tests_properties(dds_doorbell PROPERTIES TIMEOUT 60)

add_test(NAME dds_loopback_only
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/loopback_only.sh $<TARGET_FILE:dds_peer>
    ${CMAKE_CURRENT_SOURCE_DIR}/profiles)
set_tests_properties(dds_round_trip dds_profile_guard dds_endpoints dds_loopback_only
  PROPERTIES TIMEOUT 120 LABELS dds)

# Every test above runs inside the suite-wide loopback guard (cmake/LoopbackGuard.cmake).
trajswarm_guard_dds_tests()
