# The request as a value (PlanRequestData, its fingerprint and byte form) and its validation into
# a cost model and a plan session: shared by the coordinator and its clients, no transport.
# Cancel tokens hash with OpenSSL's libcrypto (libssl-dev, which Fast DDS needs too).
find_package(OpenSSL REQUIRED)
add_library(trajswarm_request STATIC protocol/plan_request.cpp protocol/request_validation.cpp
  protocol/cancel_token.cpp)
target_include_directories(trajswarm_request PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajswarm_request PUBLIC trajswarm_core PRIVATE OpenSSL::Crypto)

# The wire protocol: conversions between the core's values and the IDL types, state names.
add_library(trajswarm_protocol STATIC protocol/wire.cpp)
target_link_libraries(trajswarm_protocol PUBLIC trajswarm_request trajswarm_idl)

# What every service process needs: SIGINT/SIGTERM as a flag.
add_library(trajswarm_service_support STATIC support/shutdown_signal.cpp)
target_include_directories(trajswarm_service_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(trajswarm_service_support PUBLIC Threads::Threads)

# Transport-free coordinator logic (batch scheduling, checkpoints, worker bookkeeping), tested on
# its own.
add_library(trajswarm_service_core STATIC coordinator/batch_scheduler.cpp
  coordinator/checkpoint.cpp coordinator/worker_registry.cpp)
target_include_directories(trajswarm_service_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajswarm_service_core PUBLIC trajswarm_request)

# The coordinator service on DDS (docs/protocol.md), split by responsibility (docs/architecture.md).
add_library(trajswarm_coordinator STATIC coordinator/coordinator.cpp
  coordinator/coordinator_resume.cpp coordinator/request_publisher.cpp
  coordinator/work_dispatcher.cpp coordinator/best_claims.cpp coordinator/ignored_samples.cpp)
target_link_libraries(trajswarm_coordinator PUBLIC trajswarm_service_core trajswarm_protocol
  trajswarm_dds trajswarm_core spdlog::spdlog Threads::Threads)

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
target_link_libraries(trajswarm PRIVATE trajswarm_coordinator trajswarm_service_core
  trajswarm_protocol trajswarm_service_support trajswarm_worker trajswarm_core CLI11::CLI11
  nlohmann_json::nlohmann_json spdlog::spdlog yaml-cpp Threads::Threads)

# `cmake --install build --prefix P`: the tool in P/bin and the robot models in
# P/share/trajswarm/robots, where `robot: {model: NAME}` looks beside the executable.
install(TARGETS trajswarm RUNTIME DESTINATION bin)
install(DIRECTORY ${TRAJSWARM_DEPLOY_DIR}/robots/ DESTINATION share/trajswarm/robots
  PATTERN "*.py" EXCLUDE)
