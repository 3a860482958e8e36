# DDS Security (issue 15, item 7): a coordinator, workers and clients on the secure loopback
# profiles that deploy/dds/security/make_security.sh writes (certificates made by each test in
# its own temporary directory, never committed), against a probe participant
# (security_probe.cpp) with no certificate, with a certificate of the wrong role, or with
# permissions it signed itself. DDS domains 180-184 and 186, used by no other test.
add_executable(trajswarm_security_probe security_probe.cpp)
target_link_libraries(trajswarm_security_probe PRIVATE trajswarm_idl Threads::Threads)

set(SECURITY_CASES no_certificate worker_cannot_publish_status client_cannot_publish_answers
  plan_end_to_end revoked_certificate one_coordinator)
include(${PROJECT_SOURCE_DIR}/tests/support/case_tests.cmake)
trajswarm_add_case_tests(security ${CMAKE_CURRENT_SOURCE_DIR}/test_security.sh
  trajswarm_security_probe 120 DOMAINS 180 184 186 186 CASES ${SECURITY_CASES})

trajswarm_guard_dds_tests()
