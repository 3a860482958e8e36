# Wire types of the distributed planner, generated from trajswarm.idl by fastddsgen at build time.
# Consumers include <trajswarm_idl/trajswarm.h> and <trajswarm_idl/trajswarmPubSubTypes.h>.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(TRAJSWARM_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/trajswarm.idl)
set(TRAJSWARM_IDL_INCLUDE_DIR ${CMAKE_BINARY_DIR}/idl_gen)
set(TRAJSWARM_IDL_GEN_DIR ${TRAJSWARM_IDL_INCLUDE_DIR}/trajswarm_idl)
set(TRAJSWARM_IDL_GENERATED
  ${TRAJSWARM_IDL_GEN_DIR}/trajswarm.h
  ${TRAJSWARM_IDL_GEN_DIR}/trajswarm.cxx
  ${TRAJSWARM_IDL_GEN_DIR}/trajswarmPubSubTypes.h
  ${TRAJSWARM_IDL_GEN_DIR}/trajswarmPubSubTypes.cxx)

# -cs: without it fastddsgen treats identifiers case-insensitively and chokes on `Type type;`.
add_custom_command(
  OUTPUT ${TRAJSWARM_IDL_GENERATED}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TRAJSWARM_IDL_GEN_DIR}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -cs -replace -d ${TRAJSWARM_IDL_GEN_DIR} ${TRAJSWARM_IDL_FILE}
  DEPENDS ${TRAJSWARM_IDL_FILE}
  COMMENT "fastddsgen: generating DDS types from trajswarm.idl"
  VERBATIM)

add_library(trajswarm_idl STATIC
  ${TRAJSWARM_IDL_GEN_DIR}/trajswarm.cxx
  ${TRAJSWARM_IDL_GEN_DIR}/trajswarmPubSubTypes.cxx)
# SYSTEM: generated headers are not ours to keep warning-free in every consumer's flags.
target_include_directories(trajswarm_idl SYSTEM PUBLIC ${TRAJSWARM_IDL_INCLUDE_DIR})
target_link_libraries(trajswarm_idl PUBLIC fastrtps fastcdr)
set_target_properties(trajswarm_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
