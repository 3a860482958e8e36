#pragma once
// What a run is, whoever asks for it: the engine, its seed, its parameter overrides and the
// budget. One value type for the in-process planner (PlanOptions), the transport-free session
// (PlanSessionSpec), the CLI and the coordinator's requests (converted from the wire in
// services/protocol/plan_request.hpp). One convention for "no limit": Budget's (a count or
// max_wall_seconds of 0 is unlimited, max_wall_seconds +inf too, target_cost -inf is no target).
#include <cstdint>
#include <string>

#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/plan_defaults.hpp"

namespace trajswarm {

struct RunRequest {
    std::string algorithm = "ga";  // one of available_algorithms()
    std::uint64_t seed = 1;
    AlgorithmParameters parameters;  // overrides of planner_defaults(algorithm)
    Budget budget = default_plan_budget();
};

}  // namespace trajswarm
