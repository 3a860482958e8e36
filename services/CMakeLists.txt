# Transport-free service logic (batch scheduling, request bookkeeping), tested on its own.
add_library(trajswarm_service_core STATIC coordinator/batch_scheduler.cpp
  coordinator/checkpoint.cpp coordinator/plan_request.cpp coordinator/request_validation.cpp
  coordinator/worker_registry.cpp)
target_include_directories(trajswarm_service_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajswarm_service_core PUBLIC trajswarm_core)

# The coordinator service on DDS (docs/protocol.md).
add_library(trajswarm_coordinator STATIC coordinator/coordinator.cpp coordinator/wire.cpp
  coordinator/shutdown_signal.cpp)
target_link_libraries(trajswarm_coordinator PUBLIC trajswarm_service_core trajswarm_dds
  trajswarm_core spdlog::spdlog Threads::Threads)

# The `trajswarm` command-line tool: one binary, subcommands.
file(GLOB TRAJSWARM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
# `trajswarm --version`: the project version, and the git commit read at every build.
set(TRAJSWARM_GIT_COMMIT_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/trajswarm_git_commit.cpp)
add_custom_target(trajswarm_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${TRAJSWARM_GIT_COMMIT_SOURCE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/write_version.cmake
  BYPRODUCTS ${TRAJSWARM_GIT_COMMIT_SOURCE}
  COMMENT "Reading the git commit for trajswarm --version")
set_source_files_properties(${TRAJSWARM_GIT_COMMIT_SOURCE} PROPERTIES GENERATED TRUE)
add_executable(trajswarm ${TRAJSWARM_CLI_SOURCES} ${TRAJSWARM_GIT_COMMIT_SOURCE})
add_dependencies(trajswarm trajswarm_git_commit)
target_compile_definitions(trajswarm PRIVATE TRAJSWARM_VERSION="${PROJECT_VERSION}")
target_link_libraries(trajswarm PRIVATE trajswarm_coordinator trajswarm_service_core trajswarm_worker trajswarm_core CLI11::CLI11
  nlohmann_json::nlohmann_json spdlog::spdlog yaml-cpp Threads::Threads)

# `cmake --install build --prefix P`: the tool in P/bin and the robot models in
# P/share/trajswarm/robots, where `robot: {model: NAME}` looks beside the executable.
install(TARGETS trajswarm RUNTIME DESTINATION bin)
install(DIRECTORY ${TRAJSWARM_DEPLOY_DIR}/robots/ DESTINATION share/trajswarm/robots
  PATTERN "*.py" EXCLUDE)
