# The DDS layer of the distributed planner: checked participant creation from an XML profile,
# topics, QoS classes and typed writer/reader wrappers. Independent of trajswarm_core.
add_library(trajswarm_dds STATIC
  src/participant.cpp
  src/qos.cpp
  src/guarded_type.cpp
  src/settings.cpp
  src/topics.cpp
  src/wire_bounds.cpp)
target_include_directories(trajswarm_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trajswarm_dds PUBLIC trajswarm_idl fastrtps fastcdr spdlog::spdlog)
# Where deploy/dds/loopback.xml lives (default profile).
target_compile_definitions(trajswarm_dds PRIVATE TRAJSWARM_DEPLOY_DIR="${CMAKE_SOURCE_DIR}/deploy")
set_target_properties(trajswarm_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)
