#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm watch [--request ID] [--format json|text] [--domain N] [--profile FILE.xml]`: prints
// status, progress and best-trajectory updates as JSON lines on stdout (--format text: one
// progress line per request instead). Status and best are durable, so a watch
// started mid-run gets the current best at once. With --request it exits when that request ends
// (0 SUCCEEDED, 1 FAILED or CANCELLED, 2 REJECTED), after its final best; without, it runs until
// SIGINT/SIGTERM.
void add_watch_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
