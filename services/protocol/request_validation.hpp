#pragma once
// Turns an untrusted plan request into everything a run needs, or a reason to reject it. The
// scenario goes through build_scenario (the loader's own validation), the algorithm, parameters
// and budget through the same checks as the in-process planner (PlanSession), plus the
// coordinator's own limits. Never crashes on bad input: every problem is an Error naming it.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "protocol/plan_request.hpp"
#include "trajswarm/planning/plan_session.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::coordinator {

struct RequestLimits {
    // Largest batch per iteration (GA population, PSO swarm_size, SA neighbours).
    std::size_t max_population = 4096;
    // Largest scenario YAML + URDF text accepted.
    std::size_t max_request_bytes = 1 << 20;
    // Larger evaluation, iteration or stall counts are refused as absurd.
    std::uint64_t max_count = 1'000'000'000;
    // Work of one iteration: population x decision dimension x path samples. The default is 256
    // times that of population 64 on the shipped scenarios (64 x 33 x 64).
    std::uint64_t max_work_per_iteration = 1u << 25;
    // Estimated checkpoint size (population x dimension x 8 bytes x 4 vectors per candidate).
    std::uint64_t max_checkpoint_bytes = 64u << 20;
    // Iterations a summary may record (the wire's HISTORY_MAX): max_evaluations / population.
    std::uint64_t max_iterations_recorded = 1'000'000;
};

struct ValidatedRequest {
    std::unique_ptr<CostModel> model;  // the scenario's cost model (bounds, guess, exports)
    PlanSessionSpec spec;
    std::unique_ptr<PlanSession> session;  // fresh, at its first iteration
};

// The PlanSession description of a request: its algorithm, parameters, seed and budget (see
// request_budget), the model's search box and initial guess. Throws Error for mismatched or
// repeated parameter names.
PlanSessionSpec session_spec(const PlanRequestData& request, const CostModel& model);

// The request's budget: max_evaluations 0 means the planner's default (20,000); max_iterations,
// stall_iterations 0 and max_wall_seconds 0 or +inf mean no limit of that kind; target_cost <= 0
// means no target. Throws Error for a NaN or negative wall time, a non-finite target or a count
// above limits.max_count.
Budget request_budget(const PlanRequestData& request, const RequestLimits& limits);

// Everything checked, in this order: request id (not empty, at most 64 characters), size of the
// scenario texts, algorithm, parameter lists, population cap, budget, nesting and element counts
// of the YAML and URDF texts (document_limits.hpp), scenario (build_scenario),
// session (parameter values and ranges, first batch within the budget). Throws Error.
ValidatedRequest validate_request(const PlanRequestData& request, const RequestLimits& limits);

}  // namespace trajswarm::coordinator
