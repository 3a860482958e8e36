#include "plot_command.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "cli_common.hpp"

extern char** environ;

namespace trajswarm::cli {
namespace {

namespace fs = std::filesystem;

// Debian's interpreter, where python3-matplotlib and python3-yaml are installed
// (deploy/packages.txt); a python3 found first on PATH (a virtualenv) may lack them.
constexpr const char* kPython = "/usr/bin/python3";

struct PlotOptions {
    std::string result_dir;
    std::string comparison_dir;
    std::string scenario;
    std::string out_dir;
    std::string tracking_dir;  // `--tracking DIR`: deploy/tools/plot_tracking.py
    bool animate = false;
    int frames = 40;
};

std::string tools_dir() {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/tools";
}

void check_result_dir(const std::string& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw UsageError("--result: '" + dir + "' is not a directory");
    for (const char* file : {"trajectory.csv", "history.csv", "result.json"}) {
        if (!fs::is_regular_file(fs::path(dir) / file, ec))
            throw UsageError("--result: '" + dir + "' is not a result directory (no " + file + ")");
    }
}

void check_comparison_dir(const std::string& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw UsageError("--comparison: '" + dir + "' is not a directory");
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        if (!entry.is_directory(ec))
            continue;
        if (fs::is_regular_file(entry.path() / "result.json", ec))
            return;
        // DIR/<algorithm>/seedN/result.json, as deploy/make_results.sh writes them
        for (const auto& inner : fs::directory_iterator(entry.path(), ec)) {
            if (inner.is_directory(ec) && fs::is_regular_file(inner.path() / "result.json", ec))
                return;
        }
    }
    throw UsageError("--comparison: '" + dir +
                     "' holds no result directory (expected DIR/<run>/result.json or "
                     "DIR/<algorithm>/<seed>/result.json)");
}

// The tracking plots of `trajswarm track --result DIR` (tracking_errors.png, tracking_torques.png).
int run_tracking_plot(const PlotOptions& o) {
    if (!o.result_dir.empty() || !o.comparison_dir.empty() || !o.scenario.empty())
        throw UsageError("plot: --tracking DIR takes no --result, --comparison or --scenario");
    std::error_code ec;
    if (!fs::is_regular_file(fs::path(o.tracking_dir) / "tracking.json", ec))
        throw UsageError("--tracking: '" + o.tracking_dir +
                         "' holds no tracking.json (run `trajswarm track --result DIR` first)");
    std::vector<std::string> arguments{tools_dir() + "/plot_tracking.py", o.tracking_dir};
    if (!o.out_dir.empty())
        arguments.insert(arguments.end(), {"--out", o.out_dir});
    const int status = run_program(kPython, arguments);
    if (status == 0 || status == kUsageExitCode)
        return status;
    throw std::runtime_error(arguments[0] + " failed with exit status " + std::to_string(status));
}

int run_plot(const PlotOptions& o) {
    if (!o.tracking_dir.empty())
        return run_tracking_plot(o);
    const bool comparison = !o.comparison_dir.empty();
    if (comparison == !o.result_dir.empty())
        throw UsageError("plot: give exactly one of --result DIR and --comparison DIR");
    if (comparison)
        check_comparison_dir(o.comparison_dir);
    else
        check_result_dir(o.result_dir);
    std::error_code ec;
    if (!o.scenario.empty() && !fs::is_regular_file(o.scenario, ec))
        throw UsageError("--scenario: no such file '" + o.scenario + "'");

    std::vector<std::string> arguments{
        tools_dir() + (comparison ? "/plot_comparison.py" : "/plot_result.py"),
        comparison ? o.comparison_dir : o.result_dir};
    if (!o.scenario.empty())
        arguments.insert(arguments.end(), {"--scenario", o.scenario});
    if (!o.out_dir.empty())
        arguments.insert(arguments.end(), {"--out", o.out_dir});
    if (o.animate) {
        if (comparison)
            throw UsageError("--animate: only with --result (one trajectory)");
        if (o.frames < 2 || o.frames > 1000)
            throw UsageError("--frames: must be in [2, 1000], got " + std::to_string(o.frames));
        arguments.insert(arguments.end(), {"--animate", "--frames", std::to_string(o.frames)});
    }
    const int status = run_program(kPython, arguments);
    // The scripts exit 2 on bad input (their message is already on stderr), like this tool.
    if (status == 0 || status == kUsageExitCode)
        return status;
    throw std::runtime_error(arguments[0] + " failed with exit status " + std::to_string(status));
}

}  // namespace

int run_program(const std::string& program, const std::vector<std::string>& arguments) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& a : arguments)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    // Whatever this process buffered must come out before the child's output.
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    pid_t pid = 0;
    const int spawn_error =
        posix_spawn(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ);
    if (spawn_error != 0)
        throw std::runtime_error("cannot run " + program + ": " + std::strerror(spawn_error));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR)
            throw std::runtime_error("waitpid on " + program + ": " + std::strerror(errno));
    }
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    if (WIFSIGNALED(status))
        throw std::runtime_error(program + " killed by signal " + std::to_string(WTERMSIG(status)));
    throw std::runtime_error(program + " ended abnormally");
}

void add_plot_command(CLI::App& app, std::function<int()>& action) {
    auto options = std::make_shared<PlotOptions>();
    CLI::App* sub = app.add_subcommand(
        "plot", "draw the PNG plots of a result directory, or compare the algorithms' results");
    auto* result = sub->add_option("--result", options->result_dir,
                                   "result directory written by `trajswarm plan --out`");
    auto* comparison = sub->add_option(
        "--comparison", options->comparison_dir,
        "folder holding one result directory per algorithm (e.g. out/two_obstacles)");
    result->excludes(comparison);
    sub->add_option("--scenario", options->scenario,
                    "scenario YAML (default: the scenario path recorded in result.json)");
    sub->add_option("--out", options->out_dir, "folder for the plots (default: the input folder)");
    sub->add_option("--tracking", options->tracking_dir,
                    "result directory holding tracking.csv/json of `trajswarm track`");
    sub->add_flag("--animate", options->animate,
                  "with --result: also write arm_animation.gif, the arm moving along the "
                  "trajectory");
    sub->add_option("--frames", options->frames, "frames of the animation (2-1000)")
        ->capture_default_str();
    sub->callback([options, &action] { action = [options] { return run_plot(*options); }; });
}

}  // namespace trajswarm::cli
