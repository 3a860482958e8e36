# Suite-wide loopback guard (README.md): loopback_guard_start starts a capture daemon before the
# first test, loopback_guard_check stops it after the last and fails if any RTPS frame left on a
# non-loopback interface in between. Tests join the fixture through trajswarm_guard_dds_tests()
# (cmake/LoopbackGuard.cmake). Both report skipped (77) without root / CAP_NET_RAW.
set(TRAJSWARM_LOOPBACK_GUARD ${CMAKE_CURRENT_SOURCE_DIR}/loopback_guard.py)
set(TRAJSWARM_LOOPBACK_GUARD_STATE ${CMAKE_BINARY_DIR}/loopback_guard)

add_test(NAME loopback_guard_start
  COMMAND /usr/bin/python3 ${TRAJSWARM_LOOPBACK_GUARD} start
    --state-dir ${TRAJSWARM_LOOPBACK_GUARD_STATE})
set_tests_properties(loopback_guard_start PROPERTIES
  FIXTURES_SETUP loopback_guard SKIP_RETURN_CODE 77 TIMEOUT 30 LABELS loopback_guard)
add_test(NAME loopback_guard_check
  COMMAND /usr/bin/python3 ${TRAJSWARM_LOOPBACK_GUARD} stop
    --state-dir ${TRAJSWARM_LOOPBACK_GUARD_STATE})
set_tests_properties(loopback_guard_check PROPERTIES
  FIXTURES_CLEANUP loopback_guard SKIP_RETURN_CODE 77 TIMEOUT 60 LABELS loopback_guard)

# The classifier and the BPF filter on synthetic frames (sends nothing).
add_test(NAME loopback_guard_selftest COMMAND /usr/bin/python3 ${TRAJSWARM_LOOPBACK_GUARD} selftest)
# Negative control with its own daemon, in a private network namespace: outside the fixture (and
# invisible to the suite-wide daemon), so its deliberate leak trips only its own check.
add_test(NAME loopback_guard_detects
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_detects.sh ${TRAJSWARM_LOOPBACK_GUARD}
    ${CMAKE_CURRENT_BINARY_DIR}/detects)
set_tests_properties(loopback_guard_selftest loopback_guard_detects PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 60 LABELS loopback_guard)

# At the end of the configure: warn about any test left outside the fixture (this directory's are
# exempt). EVAL: a deferred call's arguments would otherwise be expanded at the top level.
if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.19)
  cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${CMAKE_SOURCE_DIR}]]
    CALL trajswarm_loopback_guard_audit [[${CMAKE_CURRENT_SOURCE_DIR}]])")
endif()
