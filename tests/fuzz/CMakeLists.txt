# Fuzzing (issue 15, item 8): one LLVMFuzzerTestOneInput per input a participant or a file can
# feed the service (docs/testing.md, "Fuzzing"):
#   scenario    scenario YAML -> document limits -> build_scenario
#   urdf        robot URDF -> document limits -> RobotModel::from_urdf_string
#   checkpoint  a checkpoint file -> decode_checkpoint -> PlanSession::restore
#   wire        CDR bytes of any of the nine wire types -> GuardedType deserialize, getKey
# Always built: fuzz_replay_<target> (replay_main.cpp, the default compiler), which ctest runs
# on the committed corpus tests/fuzz/corpus/<target>/ (seeds and regression inputs).
# With -DTRAJSWARM_FUZZ=ON and clang: fuzz_<target>, the libFuzzer binaries
# (-fsanitize=fuzzer,address); tests/fuzz/run_fuzzers.sh builds and runs them.
set(TRAJSWARM_FUZZ_TARGETS scenario urdf checkpoint wire)
set(TRAJSWARM_FUZZ_LIBS_scenario trajswarm_core console_bridge)
set(TRAJSWARM_FUZZ_LIBS_urdf trajswarm_core console_bridge)
set(TRAJSWARM_FUZZ_LIBS_checkpoint trajswarm_service_core trajswarm_core)
set(TRAJSWARM_FUZZ_LIBS_wire trajswarm_dds)

foreach(target ${TRAJSWARM_FUZZ_TARGETS})
  add_executable(fuzz_replay_${target} replay_main.cpp fuzz_${target}.cpp)
  target_link_libraries(fuzz_replay_${target} PRIVATE ${TRAJSWARM_FUZZ_LIBS_${target}})
  target_include_directories(fuzz_replay_${target} PRIVATE ${PROJECT_SOURCE_DIR}/services)
  add_test(NAME fuzz_replay_${target}
    COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_replay_${target} PROPERTIES TIMEOUT 120)
  if(TRAJSWARM_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE ${TRAJSWARM_FUZZ_LIBS_${target}})
    target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/services)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# Writes the generated seeds of the corpus (checkpoints, wire samples); run by hand.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE trajswarm_service_core trajswarm_core trajswarm_dds)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/services)

trajswarm_guard_dds_tests()
