# Suite-wide loopback guard (tests/loopback_guard/README.md): every ctest test runs inside the
# loopback_guard fixture, whose setup (loopback_guard_start) starts a capture daemon and whose
# cleanup (loopback_guard_check) fails if an RTPS frame left on a non-loopback interface meanwhile.

# trajswarm_guard_dds_tests(): call it at the END of a tests CMakeLists.txt. Every test added so far
# in that directory gets FIXTURES_REQUIRED loopback_guard (appended to what it has): all of them,
# not only the dds-labelled ones, since the guard covers the whole suite. Subdirectories need
# their own call (before CMake 3.28 a test's properties can only be set where it was added).
function(trajswarm_guard_dds_tests)
  get_property(tests DIRECTORY PROPERTY TESTS)
  foreach(test IN LISTS tests)
    get_test_property(${test} FIXTURES_SETUP setup)
    get_test_property(${test} FIXTURES_CLEANUP cleanup)
    get_test_property(${test} FIXTURES_REQUIRED required)
    # The fixture's own tests, and tests already guarded (a second call), stay as they are.
    if(NOT "loopback_guard" IN_LIST setup AND NOT "loopback_guard" IN_LIST cleanup
        AND NOT "loopback_guard" IN_LIST required)
      set_property(TEST ${test} APPEND PROPERTY FIXTURES_REQUIRED loopback_guard)
    endif()
    set_property(GLOBAL APPEND PROPERTY TRAJSWARM_LOOPBACK_GUARDED_TESTS ${test})
  endforeach()
endfunction()

# Configure-time audit, run at the end of the top-level directory: warns about every test that is
# outside the fixture (a directory without the call, or tests added after it), so that the
# "whole suite" stays the whole suite. Tests of the directories in ARGN are exempt.
function(trajswarm_loopback_guard_audit)
  get_property(guarded GLOBAL PROPERTY TRAJSWARM_LOOPBACK_GUARDED_TESTS)
  set(pending ${CMAKE_SOURCE_DIR})
  set(unguarded "")
  while(pending)
    list(POP_FRONT pending dir)
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    list(APPEND pending ${subdirs})
    if(dir IN_LIST ARGN)
      continue()
    endif()
    get_property(tests DIRECTORY ${dir} PROPERTY TESTS)
    foreach(test IN LISTS tests)
      if(NOT test IN_LIST guarded)
        file(RELATIVE_PATH where ${CMAKE_SOURCE_DIR} ${dir})
        if(where STREQUAL "")
          set(where ".")
        endif()
        list(APPEND unguarded "${test} (${where})")
      endif()
    endforeach()
  endwhile()
  if(unguarded)
    list(JOIN unguarded "\n  " listed)
    message(WARNING "Loopback guard: these ctest tests are outside the suite-wide loopback_guard "
      "fixture; add trajswarm_guard_dds_tests() at the end of their CMakeLists.txt:\n  ${listed}")
  endif()
endfunction()
