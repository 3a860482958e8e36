# The example client app against a coordinator and two workers (DDS domain 228; 229 is reserved
# for a second example test). A shell script: it starts and stops the processes by PID.
add_test(NAME example_submit_and_watch
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_submit_and_watch.sh $<TARGET_FILE:trajswarm>
    $<TARGET_FILE:trajswarm_example_submit_and_watch> ${TRAJSWARM_DEPLOY_DIR})
set_tests_properties(example_submit_and_watch PROPERTIES TIMEOUT 120 LABELS dds)

# The examples of the core API against the CLI (no DDS).
add_test(NAME example_core_api
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_core_examples.sh $<TARGET_FILE:trajswarm>
    $<TARGET_FILE:trajswarm_example_evaluate_one_candidate>
    $<TARGET_FILE:trajswarm_example_ask_tell> ${TRAJSWARM_DEPLOY_DIR})
set_tests_properties(example_core_api PROPERTIES TIMEOUT 120)

trajswarm_guard_dds_tests()
