# Example client apps: templates that users copy for their own programs (docs/client_example.md).
# They link only the generated wire types (trajswarm_idl, which brings Fast DDS: fastrtps and
# fastcdr), never trajswarm's own libraries, to show exactly what a client needs.
add_executable(trajswarm_example_submit_and_watch 01_submit_and_watch.cpp)
target_link_libraries(trajswarm_example_submit_and_watch PRIVATE trajswarm_idl)
# The loopback-only profile shipped in deploy/dds/, the default of --profile.
target_compile_definitions(trajswarm_example_submit_and_watch PRIVATE
  TRAJSWARM_EXAMPLE_DEFAULT_PROFILE="${TRAJSWARM_DEPLOY_DIR}/dds/loopback.xml")

# Examples of the core API (docs/architecture.md, "Where to start"): they link the core library,
# no DDS. Built and run by tests/examples.
add_executable(trajswarm_example_evaluate_one_candidate 02_evaluate_one_candidate.cpp)
target_link_libraries(trajswarm_example_evaluate_one_candidate PRIVATE trajswarm_problem)
add_executable(trajswarm_example_ask_tell 03_ask_tell.cpp)
target_link_libraries(trajswarm_example_ask_tell PRIVATE trajswarm_planning)
