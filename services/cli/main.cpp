// `trajswarm`: one binary, subcommands. Parsing errors and bad input exit with code 2 and a
// message; internal failures with 1.
#include <functional>
#include <iostream>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "cancel_command.hpp"
#include "cli_common.hpp"
#include "coordinator_command.hpp"
#include "evaluate_command.hpp"
#include "export_command.hpp"
#include "plan_command.hpp"
#include "plot_command.hpp"
#include "robot_command.hpp"
#include "track_command.hpp"
#include "trajswarm/core/error.hpp"
#include "watch_command.hpp"
#include "worker_command.hpp"

int main(int argc, char** argv) {
    // Logs go to stderr so that stdout carries only the JSON/CSV a caller parses.
    spdlog::set_default_logger(spdlog::stderr_color_mt("trajswarm"));
    spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

    CLI::App app{"trajswarm: optimal trajectories for 6-axis arms (NURBS + metaheuristics)"};
    // Handled before parsing, which requires a subcommand; declared for --help.
    app.add_flag("--version", "print the version (and the git commit built from) and exit");
    if (argc == 2 && std::string(argv[1]) == "--version") {
        std::cout << trajswarm::cli::version_string() << "\n";
        return 0;
    }
    app.require_subcommand(1);
    std::function<int()> action;
    trajswarm::cli::add_robot_command(app, action);
    trajswarm::cli::add_evaluate_command(app, action);
    trajswarm::cli::add_worker_command(app, action);
    trajswarm::cli::add_plan_command(app, action);
    trajswarm::cli::add_plot_command(app, action);
    trajswarm::cli::add_coordinator_command(app, action);
    trajswarm::cli::add_watch_command(app, action);
    trajswarm::cli::add_cancel_command(app, action);
    trajswarm::cli::add_track_command(app, action);
    trajswarm::cli::add_export_command(app, action);

    try {
        trajswarm::cli::apply_domain_environment(app, argc, argv);
    } catch (const trajswarm::cli::UsageError& e) {
        spdlog::error("{}", e.what());
        return trajswarm::cli::kUsageExitCode;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return trajswarm::cli::kUsageExitCode;
    }
    try {
        return action ? action() : trajswarm::cli::kUsageExitCode;
    } catch (const trajswarm::cli::UsageError& e) {
        spdlog::error("{}", e.what());
        return trajswarm::cli::kUsageExitCode;
    } catch (const trajswarm::Error& e) {
        spdlog::error("{}", e.what());
        return trajswarm::cli::kUsageExitCode;
    } catch (const std::exception& e) {
        spdlog::critical("internal error: {}", e.what());
        return 1;
    }
}
