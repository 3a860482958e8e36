#include "cli_common.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "trajswarm/dds/settings.hpp"

// Written at build time by services/cli/write_version.cmake.
extern const char* const trajswarm_git_commit;

namespace trajswarm::cli {

std::vector<double> parse_number_list(const std::string& text, std::size_t count,
                                      const std::string& what) {
    std::vector<double> values;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        const std::string item =
            text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const char* begin = item.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(begin, &end);
        while (end && (*end == ' ' || *end == '\t'))
            ++end;
        if (item.empty() || end == begin || *end != '\0') {
            throw UsageError(what + ": '" + item + "' is not a number (expected " +
                             std::to_string(count) + " comma-separated values)");
        }
        if (!std::isfinite(v) || errno == ERANGE) {
            throw UsageError(what + ": value " + std::to_string(values.size() + 1) + " ('" + item +
                             "') is not finite");
        }
        values.push_back(v);
        if (comma == std::string::npos)
            break;
        start = comma + 1;
    }
    if (values.size() != count) {
        throw UsageError(what + ": expected " + std::to_string(count) + " values, got " +
                         std::to_string(values.size()));
    }
    return values;
}

double parse_duration(const std::string& text, const std::string& what) {
    double unit = 1.0;
    std::string number = text;
    if (!number.empty()) {
        switch (number.back()) {
            case 's':
                unit = 1.0;
                number.pop_back();
                break;
            case 'm':
                unit = 60.0;
                number.pop_back();
                break;
            case 'h':
                unit = 3600.0;
                number.pop_back();
                break;
            case 'd':
                unit = 86400.0;
                number.pop_back();
                break;
            default:
                break;
        }
    }
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(number.c_str(), &end);
    if (number.empty() || end != number.c_str() + number.size() || errno == ERANGE ||
        !std::isfinite(value) || value < 0.0 || number.front() == ' ') {
        throw UsageError(what + ": '" + text +
                         "' is not a duration (a number >= 0 with s, m, h or d, e.g. 90, 30m, 1d)");
    }
    return value * unit;
}

void apply_domain_environment(CLI::App& app, int argc, const char* const* argv) {
    const char* value = std::getenv(kDomainEnvironment);
    if (value != nullptr && *value != '\0') {
        char* end = nullptr;
        errno = 0;
        const long domain = std::strtol(value, &end, 10);
        const bool valid = end != value && *end == '\0' && errno == 0 && domain >= 0 &&
                           domain <= dds::kMaxDomainId;
        if (!valid) {
            for (int i = 1; i < argc; ++i) {
                if (std::strcmp(argv[i], "--domain") == 0 ||
                    std::strncmp(argv[i], "--domain=", 9) == 0)
                    return;  // the flag wins; the variable is not used
            }
            throw UsageError(std::string(kDomainEnvironment) + "='" + value +
                             "' is not a DDS domain id (an integer in [0, " +
                             std::to_string(dds::kMaxDomainId) + "])");
        }
    }
    // Set even when the variable is unset, so that --help names it.
    std::vector<CLI::App*> pending{&app};
    while (!pending.empty()) {
        CLI::App* command = pending.back();
        pending.pop_back();
        if (CLI::Option* option = command->get_option_no_throw("--domain"))
            option->envname(kDomainEnvironment);
        for (CLI::App* sub : command->get_subcommands([](CLI::App*) { return true; }))
            pending.push_back(sub);
    }
}

std::string version_string() {
    std::string text = std::string("trajswarm ") + TRAJSWARM_VERSION;
    if (*trajswarm_git_commit != '\0')
        text += std::string(" (commit ") + trajswarm_git_commit + ")";
    return text;
}

std::vector<std::string> robot_search_path() {
    std::vector<std::string> path;
    if (const char* value = std::getenv(kRobotPathEnvironment)) {
        std::string text = value;
        std::size_t start = 0;
        while (start <= text.size()) {
            const std::size_t colon = text.find(':', start);
            const std::string entry =
                text.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
            if (!entry.empty())
                path.push_back(entry);
            if (colon == std::string::npos)
                break;
            start = colon + 1;
        }
    }
    std::error_code error;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
    if (!error) {
        const std::filesystem::path installed =
            exe.parent_path().parent_path() / "share" / "trajswarm" / "robots";
        if (std::filesystem::is_directory(installed, error))
            path.push_back(installed.string());
    }
    path.push_back(std::string(TRAJSWARM_DEPLOY_DIR) + "/robots");
    return path;
}

std::string default_robot_urdf() {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/robots/kr15/kr15.urdf";
}

std::string default_robot_limits() {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/robots/kr15/kr15_limits.yaml";
}

}  // namespace trajswarm::cli
