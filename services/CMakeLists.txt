# Transport-free service logic (batch scheduling, request bookkeeping), tested on its own.
add_library(trajswarm_service_core STATIC coordinator/batch_scheduler.cpp)
target_include_directories(trajswarm_service_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajswarm_service_core PUBLIC trajswarm_core)

# The `trajswarm` command-line tool: one binary, subcommands.
file(GLOB TRAJSWARM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(trajswarm ${TRAJSWARM_CLI_SOURCES})
target_link_libraries(trajswarm PRIVATE trajswarm_service_core trajswarm_worker trajswarm_core CLI11::CLI11
  nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
