#pragma once
// A worker's cost is only a claim. Before a candidate may become the best, the coordinator
// evaluates it itself: the cost is a pure function of (scenario, x), so an honest worker's claim
// is bit-identical and nothing changes. A claim that does not hold is replaced by the real cost
// (logged), and the next lowest claim is checked, until one holds or none beats the best: a
// forged cost can never become the result. Usually one evaluation per improvement.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trajswarm/planning/plan_session.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::coordinator {

// `results[i]` is the claimed breakdown of candidate ids[i] of the session's current iteration;
// corrected in place. Returns how many claims were corrected. `workspace` is created for `model`
// at the first evaluation and kept by the caller for the next iterations (about four in ten
// iterations of a PSO run improve the best: no workspace to build for each).
std::size_t verify_best_claims(const CostModel& model, const PlanSession& session,
                               const std::vector<std::uint64_t>& ids,
                               std::vector<CostBreakdown>& results, const std::string& request_id,
                               std::unique_ptr<CostWorkspace>& workspace);

}  // namespace trajswarm::coordinator
