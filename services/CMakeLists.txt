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
add_executable(trajswarm ${TRAJSWARM_CLI_SOURCES})
target_link_libraries(trajswarm PRIVATE trajswarm_coordinator trajswarm_service_core trajswarm_worker trajswarm_core CLI11::CLI11
  nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
