#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm evaluate --scenario FILE [--x FILE.json | --initial]`: one cost evaluation as JSON.
void add_evaluate_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
