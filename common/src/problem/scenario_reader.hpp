#pragma once
// The YAML reader every section of a scenario is parsed with (internal to problem/): typed,
// checked access to nodes, and messages that name the scenario, the field path (e.g.
// "vias[1].orientation") and the YAML line, with the closest known key for a misspelt one.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace trajswarm::scenario_detail {

// Below this norm a quaternion has no meaningful direction (same threshold as PathModel).
constexpr double kMinQuaternionNorm = 1e-9;

inline std::string join_path(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
}

inline std::string index_path(const std::string& parent, std::size_t index) {
    return parent + "[" + std::to_string(index) + "]";
}

inline std::string format_number(double value) {
    std::ostringstream out;
    out.precision(6);
    out << value;
    return out.str();
}

inline std::string lowercase(std::string text) {
    for (char& c : text)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

// Levenshtein distance, for "did you mean" hints on unknown keys.
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

// Parses YAML nodes into checked values; every failure throws Error naming the field.
class Reader {
  public:
    explicit Reader(std::string label) : label_(std::move(label)) {}

    [[noreturn]] void fail(const std::string& field, const std::string& problem,
                           const YAML::Node& where = YAML::Node()) const {
        std::string message = "scenario '" + label_ + "': ";
        if (!field.empty())
            message += field + ": ";
        message += problem;
        if (where.IsDefined()) {
            const YAML::Mark mark = where.Mark();
            if (!mark.is_null())
                message += " (line " + std::to_string(mark.line + 1) + ")";
        }
        throw Error(message);
    }

    // Without the field path: for messages about poses and obstacles.
    [[noreturn]] void fail_plain(const std::string& problem) const {
        throw Error("scenario '" + label_ + "': " + problem);
    }

    void expect_map(const YAML::Node& node, const std::string& field) const {
        if (!node.IsMap())
            fail(field, "expected a mapping (key: value lines)", node);
    }

    // Rejects duplicate and unknown keys; lists the known ones and the closest match.
    void check_keys(const YAML::Node& map, const std::string& field,
                    const std::vector<const char*>& known) const {
        std::set<std::string> seen;
        const std::string where = field.empty() ? "at the top level" : "in " + field;
        for (const auto& entry : map) {
            if (!entry.first.IsScalar())
                fail(field, "keys must be plain names", entry.first);
            const std::string key = entry.first.Scalar();
            if (!seen.insert(key).second)
                fail(field, "duplicate key '" + key + "'", entry.first);
            bool found = false;
            std::string list, closest;
            std::size_t closest_distance = std::numeric_limits<std::size_t>::max();
            for (const char* k : known) {
                found = found || key == k;
                list += (list.empty() ? "" : ", ") + std::string(k);
                const std::size_t d = edit_distance(lowercase(key), k);
                if (d < closest_distance) {
                    closest_distance = d;
                    closest = k;
                }
            }
            if (!found) {
                std::string problem = "unknown key '" + key + "' " + where;
                if (closest_distance <= 2)
                    problem += " (did you mean '" + closest + "'?)";
                problem += "; known keys: " + list;
                // The field is already in the sentence.
                fail("", problem, entry.first);
            }
        }
    }

    YAML::Node required(const YAML::Node& map, const std::string& field, const char* key) const {
        const YAML::Node node = map[key];
        if (!node)
            fail(join_path(field, key), "missing required field", map);
        return node;
    }

    // map[key], which must be there, be a mapping and hold only `known` keys.
    YAML::Node required_map(const YAML::Node& map, const std::string& field, const char* key,
                            const std::vector<const char*>& known) const {
        const YAML::Node node = required(map, field, key);
        const std::string path = join_path(field, key);
        expect_map(node, path);
        check_keys(node, path, known);
        return node;
    }

    std::string text(const YAML::Node& node, const std::string& field) const {
        if (!node.IsScalar())
            fail(field, "expected a text value", node);
        return node.Scalar();
    }

    std::string name(const YAML::Node& node, const std::string& field) const {
        const std::string value = text(node, field);
        if (value.empty())
            fail(field, "must not be empty", node);
        return value;
    }

    // A finite number from a plain scalar. yaml-cpp would accept .nan/.inf; strtod would accept
    // "nan"/"inf": both are rejected here, as are quoted strings and anything left unparsed.
    double number(const YAML::Node& node, const std::string& field) const {
        if (!node.IsScalar())
            fail(field, "expected a number", node);
        const std::string& raw = node.Scalar();
        if (node.Tag() == "!")
            fail(field, "expected a number, got the quoted text '" + raw + "'", node);
        std::string core = lowercase(raw);
        if (!core.empty() && (core[0] == '+' || core[0] == '-'))
            core.erase(0, 1);
        if (!core.empty() && core[0] == '.')
            core.erase(0, 1);
        if (core == "nan" || core == "inf" || core == "infinity")
            fail(field, "NaN or infinity is not allowed (got '" + raw + "')", node);
        errno = 0;
        char* end = nullptr;
        const double value = std::strtod(raw.c_str(), &end);
        if (raw.empty() || end != raw.c_str() + raw.size())
            fail(field, "expected a number, got '" + raw + "'", node);
        if (errno == ERANGE && std::abs(value) > 1.0)
            fail(field, "number '" + raw + "' is out of range (infinite as a double)", node);
        if (!std::isfinite(value))
            fail(field, "NaN or infinity is not allowed (got '" + raw + "')", node);
        return value;
    }

    double positive(const YAML::Node& node, const std::string& field) const {
        const double value = number(node, field);
        if (!(value > 0.0))
            fail(field, "must be positive, got " + format_number(value), node);
        return value;
    }

    double non_negative(const YAML::Node& node, const std::string& field) const {
        const double value = number(node, field);
        if (!(value >= 0.0))
            fail(field, "must not be negative, got " + format_number(value), node);
        return value;
    }

    int integer(const YAML::Node& node, const std::string& field, int min, int max) const {
        const double value = number(node, field);
        if (value != std::floor(value))
            fail(field, "expected a whole number, got " + format_number(value), node);
        if (value < min || value > max) {
            fail(field,
                 format_number(value) + " is out of range (allowed " + std::to_string(min) + ".." +
                     std::to_string(max) + ")",
                 node);
        }
        return static_cast<int>(value);
    }

    std::vector<double> numbers(const YAML::Node& node, const std::string& field, std::size_t count,
                                const char* what) const {
        if (!node.IsSequence() || node.size() != count) {
            const std::string got = node.IsSequence() ? std::to_string(node.size()) + " value(s)"
                                                      : std::string("no list");
            fail(field,
                 "expected a list of " + std::to_string(count) + " numbers (" + what + "), got " +
                     got,
                 node);
        }
        std::vector<double> values;
        for (std::size_t i = 0; i < count; ++i)
            values.push_back(number(node[i], index_path(field, i)));
        return values;
    }

    Eigen::Vector3d vector3(const YAML::Node& node, const std::string& field,
                            const char* what) const {
        const std::vector<double> v = numbers(node, field, 3, what);
        return Eigen::Vector3d(v[0], v[1], v[2]);
    }

    Eigen::Quaterniond quaternion(const YAML::Node& node, const std::string& field) const {
        const std::vector<double> v = numbers(node, field, 4, "w, x, y, z");
        Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
        if (!(q.norm() >= kMinQuaternionNorm))
            fail(field, "zero-norm quaternion", node);
        q.normalize();
        return q;
    }

  private:
    std::string label_;
};

}  // namespace trajswarm::scenario_detail
