#pragma once
// Shared by the scenario tests (test_scenario*.cpp): the values written in the shipped scenario
// files, and the loader helpers (a shipped scenario's sources, edited in one place; the error a
// build reports).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace trajswarm::test {

// The values written in deploy/scenarios/*.yaml, repeated here as the reference.
inline const std::array<double, 6> kStartJoints = {-0.66, -0.65, 0.35, 0.0, 0.30, 0.66};
inline const Eigen::Vector3d kViaPosition(1.2, 0.0, 0.7);
inline const Eigen::Vector3d kGoalPosition(0.9, 0.7, 0.4);
// Tool pointing down: rotation of pi about the base x axis, (w, x, y, z) = (0, 1, 0, 0).
inline const Eigen::Matrix3d kToolDown = Eigen::Vector3d(1, -1, -1).asDiagonal();

inline std::string scenario_path(const std::string& name) {
    return deploy_path("scenarios/" + name + ".yaml");
}

inline ScenarioSources shipped_sources(const std::string& name) {
    return trajswarm::read_scenario_sources(scenario_path(name));
}

inline std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// Replaces the single occurrence of `from`; a missing or repeated `from` fails the test.
inline std::string edit(const std::string& text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "text to replace not found: " << from;
    if (at == std::string::npos)
        return text;
    EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "text to replace repeated: " << from;
    std::string out = text;
    out.replace(at, from.size(), to);
    return out;
}

inline ScenarioSources edited(const std::string& name, const std::string& from,
                              const std::string& to) {
    ScenarioSources sources = shipped_sources(name);
    sources.yaml = edit(sources.yaml, from, to);
    return sources;
}

// Builds and returns the error message ("" and a failure if nothing was thrown).
inline std::string build_error(const ScenarioSources& sources) {
    try {
        trajswarm::build_scenario(sources);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "build_scenario accepted the document:\n" << sources.yaml;
    return "";
}

inline void expect_error(const ScenarioSources& sources, const std::vector<std::string>& parts) {
    const std::string message = build_error(sources);
    for (const std::string& part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

inline std::string format(double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    return buffer;
}

}  // namespace trajswarm::test
