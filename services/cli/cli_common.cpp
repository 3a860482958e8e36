#include "cli_common.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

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

std::string default_robot_urdf() {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/robots/kr15/kr15.urdf";
}

std::string default_robot_limits() {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/robots/kr15/kr15_limits.yaml";
}

}  // namespace trajswarm::cli
