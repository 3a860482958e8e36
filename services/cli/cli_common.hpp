#pragma once
// Shared pieces of the `trajswarm` subcommands: strict number parsing, default file locations,
// the usage-error exit code.
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// Exit code for malformed input on the command line (wrong count, NaN, non-numeric).
constexpr int kUsageExitCode = 2;
// `plan` finished and wrote its files, but the exported trajectory is not feasible
// (result.json: "feasible": false and "infeasible_reasons").
constexpr int kInfeasibleExitCode = 3;
// `plan` was stopped before its budget ran out (SIGINT/SIGTERM, --timeout, --max-wall-seconds, a
// cancel, no worker left) and wrote the best trajectory found so far (result.json: stop_reason
// says why, feasible whether it is).
constexpr int kStoppedEarlyExitCode = 4;
// Distributed `plan` gave up before anything was evaluated: no coordinator answered within
// --coordinator-wait, no worker joined within --worker-wait, or --timeout came first. Nothing
// is written.
constexpr int kNothingToPlanWithExitCode = 5;

// Thrown for bad command-line input; main() prints the message and exits with kUsageExitCode.
class UsageError : public std::runtime_error {
  public:
    explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

// Parses exactly `count` comma-separated finite numbers; `what` names the option in messages.
std::vector<double> parse_number_list(const std::string& text, std::size_t count,
                                      const std::string& what);

// A duration: a non-negative finite number with an optional unit s, m, h or d ("90", "30m",
// "1d"); returns seconds. Throws UsageError naming `what`.
double parse_duration(const std::string& text, const std::string& what);

// The environment variable that gives every DDS subcommand its default --domain.
constexpr const char* kDomainEnvironment = "TRAJSWARM_DOMAIN";

// Makes TRAJSWARM_DOMAIN the default of every --domain option under `app` (a --domain on the
// command line wins). Throws UsageError if the variable is set to something that is not a domain
// id and `argv` has no --domain to override it.
void apply_domain_environment(CLI::App& app, int argc, const char* const* argv);

// "trajswarm 0.1.0 (commit 1a2b3c4d5e6f)": the project's CMake version and the git commit the
// binary was built from ("-dirty" with uncommitted changes; no commit outside a git checkout).
std::string version_string();

// Where `robot: {model: NAME}` in a scenario is looked up, in order: the directories of
// $TRAJSWARM_ROBOT_PATH (colon-separated), the robots installed beside the executable
// (<exe dir>/../share/trajswarm/robots), and the source tree's deploy/robots it was built from.
constexpr const char* kRobotPathEnvironment = "TRAJSWARM_ROBOT_PATH";
std::vector<std::string> robot_search_path();

std::string default_robot_urdf();
std::string default_robot_limits();

}  // namespace trajswarm::cli
