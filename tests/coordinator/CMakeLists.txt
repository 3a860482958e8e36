# Coordinator tests. The unit tests need no DDS; the dds-labelled ones start the real `trajswarm`
# binary (coordinator, workers, plan/watch/cancel clients) as processes, each test case on its
# own DDS domain (218-231).
find_package(GTest REQUIRED)

foreach(test_name test_plan_session test_request_validation test_checkpoint_files
    test_worker_registry test_cancel_token)
  add_executable(${test_name} ${test_name}.cpp)
  target_link_libraries(${test_name} PRIVATE trajswarm_service_core trajswarm_core
    GTest::gtest_main Threads::Threads)
  target_compile_definitions(${test_name} PRIVATE
    TRAJSWARM_DEPLOY_DIR="${TRAJSWARM_DEPLOY_DIR}")
  add_test(NAME coordinator_${test_name} COMMAND ${test_name})
  set_tests_properties(coordinator_${test_name} PROPERTIES TIMEOUT 60 LABELS coordinator)
endforeach()

# A heartbeat-only worker (no batch reader) for the unresponsive-worker test.
add_executable(silent_worker silent_worker.cpp)
target_link_libraries(silent_worker PRIVATE trajswarm_dds)

# One executable of three files (end to end, faults, requests) over one fixture
# (coordinator_dds_fixture.hpp).
add_executable(test_coordinator_dds test_coordinator_dds_end_to_end.cpp
  test_coordinator_dds_faults.cpp test_coordinator_dds_requests.cpp coordinator_test_support.cpp)
target_include_directories(test_coordinator_dds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_coordinator_dds PRIVATE trajswarm_coordinator trajswarm_core
  nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
target_compile_definitions(test_coordinator_dds PRIVATE
  TRAJSWARM_CLI_PATH="$<TARGET_FILE:trajswarm>"
  TRAJSWARM_SILENT_WORKER_PATH="$<TARGET_FILE:silent_worker>"
  TRAJSWARM_DEPLOY_DIR="${TRAJSWARM_DEPLOY_DIR}")
add_dependencies(test_coordinator_dds trajswarm silent_worker)

# One ctest test per case, each on its own domain (see the test files).
foreach(case EndToEnd.OneTwoAndThreeWorkersGiveTheInProcessResult
    EndToEnd.WatchStartedMidRunGetsTheCurrentBestThenTheResult
    EndToEnd.CmaEsWithARestartGivesTheInProcessResult
    Faults.WorkerKilledAtTwoMomentsChangesNothing
    Faults.CoordinatorKilledAndRestartedResumesFromItsCheckpoint
    Faults.SilentWorkerOnlyDelaysTheRequestOnce
    Requests.MalformedRequestsAreRejectedAndTheNextIsServed
    Requests.CancelStopsOneRequestAndTheOtherContinues
    Requests.TwoConcurrentClientsEachGetTheirOwnResult)
  string(REPLACE "." "_" case_name ${case})
  add_test(NAME coordinator_dds_${case_name}
    COMMAND test_coordinator_dds --gtest_filter=${case})
  set_tests_properties(coordinator_dds_${case_name} PROPERTIES TIMEOUT 120 LABELS dds)
endforeach()

# Every test above runs inside the suite-wide loopback guard (cmake/LoopbackGuard.cmake).
trajswarm_guard_dds_tests()
