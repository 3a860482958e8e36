#pragma once
// What a plan uses when the request does not say: the evaluation budget, the search box, and the
// planner's own parameter choices on top of each engine's defaults (docs/algorithms.md). Shared by
// the in-process planner and PlanSession (so by the coordinator too).
#include <cstdint>
#include <string>

#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/path/path_model.hpp"

namespace trajswarm {

// The evaluation budget used when none is given (the "at most 20,000 evaluations").
constexpr std::uint64_t kDefaultPlanEvaluations = 20000;

inline Budget default_plan_budget() {
    Budget budget;
    budget.max_evaluations = kDefaultPlanEvaluations;
    return budget;
}

// The search box of the decision vector: the path model's bounds.
Bounds search_bounds(const PathModel& path);

// The engine a plan runs: `requested` (the command line's or the request's) if not empty, else
// `scenario_default` (the scenario's `algorithm:` key). Both, when given, must name an engine of
// the registry: otherwise Error naming the culprit and listing the engines (a typo in a scenario
// is reported even when the request overrides it). Error too when both are empty.
std::string choose_algorithm(const std::string& requested, const std::string& scenario_default);

// Planner defaults for an algorithm: the engine's defaults with the planner's own choices for this
// problem on top (docs/algorithms.md): GA uses tournaments of 5 (engine default: 2).
// Throws Error for an unknown algorithm.
AlgorithmParameters planner_defaults(const std::string& algorithm);

// The parameters a run uses: planner defaults, then `overrides`, then what the registry's budget
// hook (fit_parameters_to_budget) derives from the budget unless overridden: PSO's max_iterations
// (the iterations that fit in max_evaluations, or budget.max_iterations if that is smaller and
// set), SA's cooling (T reaches 1e-6 T0 as the budget runs out) and CMA-ES's lambda
// (max_evaluations / 235 within [14, 42]; 0, the engine's automatic value, without
// max_evaluations).
AlgorithmParameters resolve_parameters(const std::string& algorithm,
                                       const AlgorithmParameters& overrides, const Budget& budget);

}  // namespace trajswarm
