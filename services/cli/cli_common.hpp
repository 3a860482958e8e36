#pragma once
// Shared pieces of the `trajswarm` subcommands: strict number parsing, default file locations,
// the usage-error exit code.
#include <stdexcept>
#include <string>
#include <vector>

namespace trajswarm::cli {

// Exit code for malformed input on the command line (wrong count, NaN, non-numeric).
constexpr int kUsageExitCode = 2;
// `plan` finished and wrote its files, but the exported trajectory is not feasible
// (result.json: "feasible": false and "infeasible_reasons").
constexpr int kInfeasibleExitCode = 3;

// Thrown for bad command-line input; main() prints the message and exits with kUsageExitCode.
class UsageError : public std::runtime_error {
  public:
    explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

// Parses exactly `count` comma-separated finite numbers; `what` names the option in messages.
std::vector<double> parse_number_list(const std::string& text, std::size_t count,
                                      const std::string& what);

std::string default_robot_urdf();
std::string default_robot_limits();

}  // namespace trajswarm::cli
