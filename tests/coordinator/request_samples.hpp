#pragma once
// Requests for the coordinator tests: the shipped two_obstacles scenario as a GA request that
// validates (to spoil, store or send), and the edit in one place that spoils one.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "protocol/plan_request.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace trajswarm::coordinator::test {

// Request `id` of `client`: the shipped two_obstacles scenario with its robot files and limits,
// GA with `seed` and `max_evaluations`.
inline PlanRequestData two_obstacles_request(const std::string& id, const std::string& client,
                                             std::uint64_t seed, std::uint64_t max_evaluations) {
    const ScenarioSources sources =
        read_scenario_sources(std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/two_obstacles.yaml");
    PlanRequestData r;
    r.request_id = id;
    r.client_id = client;
    r.scenario_yaml = sources.yaml;
    r.robot_urdf = sources.urdf_xml;
    r.acceleration_limits = sources.acceleration_limits;
    r.torque_limits = sources.torque_limits;
    r.algorithm = "ga";
    r.seed = seed;
    r.max_evaluations = max_evaluations;
    return r;
}

// The request the validation and checkpoint tests start from.
inline PlanRequestData valid_request() {
    return two_obstacles_request("req-1", "client-1", 5, 400);
}

// `text` with its first `from` replaced by `to`; a `from` not in `text` fails the test.
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos)
        text.replace(at, from.size(), to);
    return text;
}

}  // namespace trajswarm::coordinator::test
