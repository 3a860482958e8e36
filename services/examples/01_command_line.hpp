#pragma once
// Example 01, part 1: the command line of trajswarm_example_submit_and_watch and the files it
// names (scenario, URDF, limits), read into plain values. Nothing of DDS here: the DDS side is
// 01_submit_and_watch.cpp. Header-only, so that the example stays one program to copy.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace example01 {

constexpr int kUsageExit = 2;
constexpr int kFailureExit = 1;

// Bad input: reported with its message, exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// --- 1. Command line --------------------------------------------------------------------------

struct Options {
    std::string scenario_file;
    std::string urdf_file;
    std::string limits_file;  // empty: the coordinator uses its placeholder limits
    std::string algorithm = "ga";
    std::uint64_t seed = 0;
    std::uint64_t max_evaluations = 20000;
    std::string request_id;  // empty: a fresh one
    std::string client_id;   // empty: a fresh one
    double timeout_seconds = 300.0;
    int domain = 0;
    std::string profile = TRAJSWARM_EXAMPLE_DEFAULT_PROFILE;
};

std::uint64_t parse_count(const std::string& text, const std::string& option) {
    bool digits = !text.empty();
    for (char c : text)
        digits = digits && c >= '0' && c <= '9';
    errno = 0;
    const unsigned long long value = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
    if (!digits || errno == ERANGE) {
        throw UsageError(option + ": '" + text + "' is not a non-negative 64-bit integer");
    }
    return value;
}

double parse_number(const std::string& text, const std::string& option) {
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
        throw UsageError(option + ": '" + text + "' is not a finite number");
    }
    return value;
}

std::string read_file(const std::string& path, const std::string& option) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw UsageError(option + ": cannot open '" + path + "': " + std::strerror(errno));
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (text.str().empty()) {
        throw UsageError(option + ": '" + path + "' is empty or not a readable file");
    }
    return text.str();
}

// A robot limits file such as deploy/robots/kr15/kr15_limits.yaml, reduced to the one-line lists
// this example understands (it links no YAML library): `KEY: [v1, v2, ...]`, every value > 0.
// Empty when the file has no line starting with `KEY:` and `required` is false.
std::vector<double> read_limit_list(const std::string& path, const std::string& name,
                                    bool required) {
    const std::string text = read_file(path, "--limits");
    const std::string key = name + ":";
    std::size_t at = text.find(key);
    while (at != std::string::npos && at != 0 && text[at - 1] != '\n') {
        at = text.find(key, at + 1);  // only at the start of a line (not in a comment)
    }
    if (at == std::string::npos && !required) {
        return {};
    }
    const std::size_t open = at == std::string::npos ? at : text.find('[', at);
    const std::size_t close = open == std::string::npos ? open : text.find(']', open);
    if (close == std::string::npos || text.find('\n', at) < close) {
        throw UsageError("--limits: '" + path + "' has no line '" + key + " [v1, v2, ...]'");
    }
    std::vector<double> limits;
    std::stringstream list(text.substr(open + 1, close - open - 1));
    for (std::string item; std::getline(list, item, ',');) {
        const std::size_t first = item.find_first_not_of(" \t");
        const std::size_t last = item.find_last_not_of(" \t");
        const std::string number =
            first == std::string::npos ? "" : item.substr(first, last - first + 1);
        limits.push_back(parse_number(number, "--limits (" + path + ")"));
        if (!(limits.back() > 0.0)) {
            throw UsageError("--limits (" + path + "): " + name + " must be positive");
        }
    }
    if (limits.empty()) {
        throw UsageError("--limits (" + path + "): the list " + name + " is empty");
    }
    return limits;
}

// rad/s^2 per joint: the file must have them.
std::vector<double> read_acceleration_limits(const std::string& path) {
    return read_limit_list(path, "acceleration_limits", true);
}

// N m per joint: optional (without them the coordinator takes the URDF's effort limits).
std::vector<double> read_torque_limits(const std::string& path) {
    return read_limit_list(path, "torque_limits", false);
}

// "<prefix>-<host>-<pid>-<random hex>": unique enough that two runs never share a request id
// (the coordinator would answer a known id with that request's result).
std::string unique_id(const char* prefix) {
    char host[64] = {};
    if (gethostname(host, sizeof host - 1) != 0)
        std::snprintf(host, sizeof host, "host");
    std::random_device device;
    char id[160];
    std::snprintf(id, sizeof id, "%s-%s-%ld-%08x%08x", prefix, host, static_cast<long>(getpid()),
                  device(), device());
    return id;
}

void print_usage() {
    std::fprintf(stderr,
                 "usage: trajswarm_example_submit_and_watch --scenario S.yaml --urdf ROBOT.urdf\n"
                 "         [--limits LIMITS.yaml] [--algorithm ga|pso|sa] [--seed N]\n"
                 "         [--max-evaluations N] [--request-id ID] [--client-id ID]\n"
                 "         [--timeout S] [--domain N] [--profile FILE.xml]\n"
                 "  --profile defaults to %s\n",
                 TRAJSWARM_EXAMPLE_DEFAULT_PROFILE);
}

Options parse_options(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string option = argv[i];
        if (option == "--help" || option == "-h") {
            print_usage();
            std::exit(0);
        }
        if (i + 1 >= argc)
            throw UsageError(option + ": missing value (or unknown option)");
        const std::string value = argv[++i];
        if (option == "--scenario")
            o.scenario_file = value;
        else if (option == "--urdf")
            o.urdf_file = value;
        else if (option == "--limits")
            o.limits_file = value;
        else if (option == "--algorithm")
            o.algorithm = value;
        else if (option == "--seed")
            o.seed = parse_count(value, option);
        else if (option == "--max-evaluations")
            o.max_evaluations = parse_count(value, option);
        else if (option == "--request-id")
            o.request_id = value;
        else if (option == "--client-id")
            o.client_id = value;
        else if (option == "--timeout")
            o.timeout_seconds = parse_number(value, option);
        else if (option == "--domain") {
            // RTPS ports are 7400 + 250 * domain + ...: above 232 they overflow 16 bits.
            const std::uint64_t domain = parse_count(value, option);
            if (domain > 232)
                throw UsageError("--domain: must be in [0, 232]");
            o.domain = static_cast<int>(domain);
        } else if (option == "--profile")
            o.profile = value;
        else
            throw UsageError("unknown option '" + option + "' (see --help)");
    }
    if (o.scenario_file.empty())
        throw UsageError("--scenario is required");
    if (o.urdf_file.empty())
        throw UsageError("--urdf is required");
    if (o.max_evaluations == 0)
        throw UsageError("--max-evaluations: must be at least 1");
    if (!(o.timeout_seconds > 0.0))
        throw UsageError("--timeout: must be > 0 seconds");
    if (o.request_id.empty())
        o.request_id = unique_id("example");
    if (o.client_id.empty())
        o.client_id = unique_id("example-client");
    // Keys are hashed in a fixed buffer by the generated code: longer ones throw inside write().
    if (o.request_id.size() > 255)
        throw UsageError("--request-id: at most 255 characters");
    return o;
}

}  // namespace example01
