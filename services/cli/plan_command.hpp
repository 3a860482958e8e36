#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm plan --in-process --scenario FILE --algorithm ga|pso|sa --seed S [--threads N]
// [--max-evaluations N] [--stall-iterations N] [--param NAME=VALUE]... [--out DIR]`: optimises a
// path and writes trajectory.csv, result.json and history.csv into DIR; prints a one-line JSON
// summary on stdout. Without --in-process (the distributed mode) it currently fails with exit 2.
void add_plan_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
