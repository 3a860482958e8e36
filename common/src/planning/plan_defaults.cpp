#include "trajswarm/planning/plan_defaults.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "trajswarm/core/error.hpp"
#include "trajswarm/core/random.hpp"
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

namespace {

bool is_engine(const std::string& name) {
    const std::vector<std::string> engines = available_algorithms();
    return std::find(engines.begin(), engines.end(), name) != engines.end();
}

}  // namespace

std::string choose_algorithm(const std::string& requested, const std::string& scenario_default) {
    if (!scenario_default.empty() && !is_engine(scenario_default)) {
        throw Error("the scenario's algorithm '" + scenario_default +
                    "' is not an engine (known: " + available_algorithm_list() + ")");
    }
    if (!requested.empty()) {
        if (!is_engine(requested)) {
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

AlgorithmParameters planner_defaults(const std::string& algorithm) {
    AlgorithmParameters parameters = default_parameters(algorithm);
    if (algorithm == "ga") {
        // Tournaments of 5 instead of the engine's 2. With 2, the population can settle in a
        // basin where the path crosses an obstacle (two_obstacles, 20,000 evaluations: seed 4 of
        // 1..20 ends infeasible). 3 fixed that (seeds 1..50 feasible), but its median stayed
        // above pagmo's sga on free at 9,901 evaluations (+3.6%); 5 is below it on all three
        // scenarios, and seeds 1..10 end feasible at 20,000 on every scenario (two_obstacles:
        // 48 of seeds 1..50). Measurements in docs/algorithms.md.
        parameters["tournament_size"] = 5;
    }
    return parameters;
}

AlgorithmParameters resolve_parameters(const std::string& algorithm,
                                       const AlgorithmParameters& overrides, const Budget& budget) {
    AlgorithmParameters parameters = planner_defaults(algorithm);
    for (const auto& [name, value] : overrides) {
        parameters[name] = value;  // unknown names are rejected by make_optimizer
    }
    if (algorithm == "pso" && overrides.count("max_iterations") == 0) {
        const double swarm = parameters.at("swarm_size");
        double iterations = parameters.at("max_iterations");
        if (budget.max_evaluations > 0 && std::isfinite(swarm) && swarm >= 1) {
            iterations = std::floor(static_cast<double>(budget.max_evaluations) / swarm);
        }
        if (budget.max_iterations > 0) {
            iterations = budget.max_evaluations > 0
                             ? std::min(iterations, static_cast<double>(budget.max_iterations))
                             : static_cast<double>(budget.max_iterations);
        }
        parameters["max_iterations"] = std::max(1.0, iterations);
    }
    if (algorithm == "sa" && overrides.count("cooling") == 0) {
        // The engine cools once per neighbour iteration, so a fixed factor ends hot on a short
        // budget (16 neighbours, 9,901 evaluations: 0.99^619 = 2e-3 of T0, about the penalties'
        // scale, docs/algorithms.md). Cool so that T reaches this fraction of T0 as the budget
        // runs out: the first iteration evaluates the start point alone, each later one
        // `neighbours` points.
        constexpr double kFinalTemperatureRatio = 1e-6;
        const double neighbours = parameters.at("neighbours");
        double iterations = 0.0;  // neighbour iterations the budget allows; 0 = unknown
        if (budget.max_evaluations > 0 && std::isfinite(neighbours) && neighbours >= 1) {
            iterations = std::floor(static_cast<double>(budget.max_evaluations - 1) / neighbours);
        }
        if (budget.max_iterations > 0) {
            const double allowed = static_cast<double>(budget.max_iterations - 1);
            iterations = budget.max_evaluations > 0 ? std::min(iterations, allowed) : allowed;
        }
        if (iterations >= 1) {
            parameters["cooling"] = portable_pow(kFinalTemperatureRatio, 1.0 / iterations);
        }
    }
    if (algorithm == "cmaes" && overrides.count("lambda") == 0) {
        // A larger population when the budget allows it: lambda = max_evaluations / 235 (at
        // least 235 generations), within [14, 42] (the engine's 4 + floor(3 ln n) and three
        // times it for the shipped scenarios' n = 33). Measured on those scenarios, seeds 1..10
        // (docs/algorithms.md): at 9,901 and 20,000 evaluations 42 put our best median at or
        // below the best pagmo anchor's in 4 of 6 cells, 14 and 28 in 3; at 2,000 and 4,000 the
        // engine's 14 was 5 to 54% lower than 42. Without max_evaluations: the engine's value.
        constexpr double kGenerationsAtLeast = 235;
        parameters["lambda"] =
            budget.max_evaluations > 0
                ? std::clamp(
                      std::floor(static_cast<double>(budget.max_evaluations) / kGenerationsAtLeast),
                      14.0, 42.0)
                : 0.0;
    }
    return parameters;
}

}  // namespace trajswarm
