#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm worker [--threads N] [--idle-spin-us US] [--cpus LIST] [--domain N]
// [--profile FILE.xml] [--name ID]`: a worker of the distributed planner; serves until
// SIGINT/SIGTERM, then leaves cleanly and exits 0.
void add_worker_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
