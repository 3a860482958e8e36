#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm robot info|fk|ik`: inspect a robot model and its kinematics.
// The chosen subcommand stores its work in `action`; main runs it after parsing.
void add_robot_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
