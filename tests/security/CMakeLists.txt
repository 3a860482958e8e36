# DDS Security (issue 15, item 7): a coordinator, workers and clients on the secure loopback
# profiles that deploy/dds/security/make_security.sh writes (certificates made by each test in
# its own temporary directory, never committed), against a probe participant
# (security_probe.cpp) with no certificate, with a certificate of the wrong role, or with
# permissions it signed itself. DDS domains 180-184, used by no other test.
add_executable(trajswarm_security_probe security_probe.cpp)
target_link_libraries(trajswarm_security_probe PRIVATE trajswarm_idl Threads::Threads)

set(SECURITY_CASES no_certificate worker_cannot_publish_status client_cannot_publish_answers
  plan_end_to_end revoked_certificate)
set(SECURITY_DOMAIN 180)
foreach(case ${SECURITY_CASES})
  add_test(NAME security_${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_security.sh ${case} ${SECURITY_DOMAIN}
      $<TARGET_FILE:trajswarm> $<TARGET_FILE:trajswarm_security_probe> ${TRAJSWARM_DEPLOY_DIR})
  set_tests_properties(security_${case} PROPERTIES TIMEOUT 120 LABELS dds)
  math(EXPR SECURITY_DOMAIN "${SECURITY_DOMAIN} + 1")
endforeach()

trajswarm_guard_dds_tests()
