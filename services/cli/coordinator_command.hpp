#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm coordinator [--state-dir DIR] [--domain N] [--profile FILE.xml] [--max-population N]
// [--max-request-bytes N] [--batch-size N] [--worker-timeout S] [--no-worker-timeout S]
// [--cpus LIST]`: serves
// plan requests over DDS until SIGINT/SIGTERM; resumes the unfinished requests checkpointed in
// DIR (default $XDG_STATE_HOME/trajswarm, else ~/.local/state/trajswarm, else
// ./trajswarm-state).
void add_coordinator_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
