#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm plan --in-process --scenario FILE --algorithm ga|pso|sa --seed S [--threads N]
// [--max-evaluations N] [--stall-iterations N] [--param NAME=VALUE]... [--out DIR]`: optimises a
// path and writes trajectory.csv, result.json and history.csv into DIR; prints a one-line JSON
// summary on stdout. Without --in-process the request goes to a coordinator over DDS
// ([--domain N] [--profile FILE.xml] [--request-id ID] [--timeout S]); the same files and summary
// (plus "request_id") come out. Exit 0 success, 1 failed/cancelled/timeout, 2 bad input or
// rejected by the coordinator.
void add_plan_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
