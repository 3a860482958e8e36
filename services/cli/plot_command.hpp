#pragma once
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm plot --result DIR [--scenario FILE] [--out DIR] [--animate [--frames N]]` draws the
// PNG plots of one result directory (deploy/tools/plot_result.py), and with --animate a GIF of the
// arm moving along the trajectory; `trajswarm plot --comparison DIR ...` the comparison
// of the per-algorithm result directories inside DIR (deploy/tools/plot_comparison.py).
void add_plot_command(CLI::App& app, std::function<int()>& action);

// Runs `program` with `arguments` (argv[1..]) directly, without a shell, with this process's
// stdout/stderr; waits and returns its exit status. Throws std::runtime_error if it cannot be
// started or does not exit normally.
int run_program(const std::string& program, const std::vector<std::string>& arguments);

}  // namespace trajswarm::cli
