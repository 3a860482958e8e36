#include "trajswarm/planning/plan_defaults.hpp"

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"

namespace trajswarm {

Bounds search_bounds(const PathModel& path) {
    Bounds bounds;
    const Eigen::VectorXd& lower = path.lower_bounds();
    const Eigen::VectorXd& upper = path.upper_bounds();
    bounds.lower.assign(lower.data(), lower.data() + lower.size());
    bounds.upper.assign(upper.data(), upper.data() + upper.size());
    return bounds;
}

std::string choose_algorithm(const std::string& requested, const std::string& scenario_default) {
    if (!scenario_default.empty() && !is_algorithm(scenario_default)) {
        throw Error("the scenario's algorithm '" + scenario_default +
                    "' is not an engine (known: " + available_algorithm_list() + ")");
    }
    if (!requested.empty()) {
        if (!is_algorithm(requested)) {
            throw Error("unknown optimization algorithm '" + requested +
                        "' (known: " + available_algorithm_list() + ")");
        }
        return requested;
    }
    if (scenario_default.empty()) {
        throw Error(
            "no algorithm: the request names none and the scenario has no `algorithm:` "
            "key (known: " +
            available_algorithm_list() + ")");
    }
    return scenario_default;
}

namespace {

// The planner's own choices over an engine's defaults, for this problem.
struct PlannerDefault {
    const char* algorithm;
    const char* parameter;
    double value;
};

const PlannerDefault kPlannerDefaults[] = {
    // GA: tournaments of 5 instead of the engine's 2. With 2, the population can settle in a
    // basin where the path crosses an obstacle (two_obstacles, 20,000 evaluations: seed 4 of
    // 1..20 ends infeasible). 3 fixed that (seeds 1..50 feasible), but its median stayed
    // above pagmo's sga on free at 9,901 evaluations (+3.6%); 5 is below it on all three
    // scenarios, and seeds 1..10 end feasible at 20,000 on every scenario (two_obstacles:
    // 48 of seeds 1..50). Measurements in docs/algorithms.md.
    {"ga", "tournament_size", 5},
};

}  // namespace

AlgorithmParameters planner_defaults(const std::string& algorithm) {
    AlgorithmParameters parameters = default_parameters(algorithm);
    for (const PlannerDefault& choice : kPlannerDefaults) {
        if (algorithm == choice.algorithm) {
            parameters[choice.parameter] = choice.value;
        }
    }
    return parameters;
}

AlgorithmParameters resolve_parameters(const std::string& algorithm,
                                       const AlgorithmParameters& overrides, const Budget& budget) {
    AlgorithmParameters parameters = planner_defaults(algorithm);
    for (const auto& [name, value] : overrides) {
        parameters[name] = value;  // unknown names are rejected by make_optimizer
    }
    fit_parameters_to_budget(algorithm, parameters, overrides, budget);
    return parameters;
}

}  // namespace trajswarm
