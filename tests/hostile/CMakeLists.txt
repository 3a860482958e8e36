# A hostile participant (tests/hostile/hostile.cpp) and one multi-process test per attack of
# issue 15 against a coordinator and two workers (DDS domains 190-199 and 160-169, used by no
# other test).
#
# The hostile program is built from the same IDL as everything else, with the bounds a sender
# could ignore taken away: its keys are `string<1024>` (so that its own key hashing can send a
# 256-character key) and its sequences unbounded. The type names and the CDR layout are the
# real ones, so every trajswarm process matches it.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
set(HOSTILE_IDL_DIR ${CMAKE_CURRENT_BINARY_DIR}/hostile_idl)
set(HOSTILE_IDL ${HOSTILE_IDL_DIR}/trajswarm.idl)
file(READ ${PROJECT_SOURCE_DIR}/idl/trajswarm.idl TRAJSWARM_IDL_TEXT)
string(REPLACE "@key string " "@key string<1024> " HOSTILE_IDL_TEXT "${TRAJSWARM_IDL_TEXT}")
string(REGEX REPLACE ", [A-Z_]+>" ">" HOSTILE_IDL_TEXT "${HOSTILE_IDL_TEXT}")
file(MAKE_DIRECTORY ${HOSTILE_IDL_DIR}/hostile_idl)
file(WRITE ${HOSTILE_IDL}.in "${HOSTILE_IDL_TEXT}")
configure_file(${HOSTILE_IDL}.in ${HOSTILE_IDL} COPYONLY)
set(HOSTILE_GENERATED
  ${HOSTILE_IDL_DIR}/hostile_idl/trajswarm.cxx
  ${HOSTILE_IDL_DIR}/hostile_idl/trajswarmPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${HOSTILE_GENERATED}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -cs -replace -d ${HOSTILE_IDL_DIR}/hostile_idl ${HOSTILE_IDL}
  DEPENDS ${HOSTILE_IDL}
  COMMENT "fastddsgen: the hostile program's unbounded copy of the wire types"
  VERBATIM)
add_executable(trajswarm_hostile hostile.cpp ${HOSTILE_GENERATED})
# Never two fastddsgen at once: both inputs are named trajswarm.idl, and two runs in parallel
# (-j2, after an IDL change) left the main types' header empty (seen twice).
add_dependencies(trajswarm_hostile trajswarm_idl)
target_include_directories(trajswarm_hostile SYSTEM PRIVATE ${HOSTILE_IDL_DIR})
target_link_libraries(trajswarm_hostile PRIVATE fastrtps fastcdr Threads::Threads)
# Generated code is not ours to keep warning-free.
set_source_files_properties(${HOSTILE_GENERATED} PROPERTIES COMPILE_OPTIONS "-w")

set(HOSTILE_ATTACKS long_keys deep_urdf forged_evaluations oversize forged_status problem_revision
  second_coordinator vanished_client spoofed_heartbeats forged_batches duplicate_id forged_cancel
  heavy flood fake_worker)
# 190-199, then 160-169 (200 and up belong to other tests).
include(${PROJECT_SOURCE_DIR}/tests/support/case_tests.cmake)
trajswarm_add_case_tests(hostile ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.sh trajswarm_hostile 180
  DOMAINS 190 199 160 169 CASES ${HOSTILE_ATTACKS})

trajswarm_guard_dds_tests()
