# The `trajswarm` command-line tool: one binary, subcommands.
file(GLOB TRAJSWARM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(trajswarm ${TRAJSWARM_CLI_SOURCES})
target_link_libraries(trajswarm PRIVATE trajswarm_core CLI11::CLI11 nlohmann_json::nlohmann_json
  spdlog::spdlog Threads::Threads)
