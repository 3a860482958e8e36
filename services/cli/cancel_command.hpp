#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm cancel ID [--wait S] [--domain N] [--profile FILE.xml]`: asks the coordinator to stop
// request ID and waits (default 10 s) until its status is terminal. Prints the final status as
// JSON on stdout. Exit 0 if the request ended CANCELLED (or had already ended), 1 on timeout.
void add_cancel_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
