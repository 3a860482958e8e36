#pragma once
// In-process planning: one CostModel, one PlanSession (plan_session.hpp: the optimiser and the
// rules below, shared with the distributed coordinator), each iteration evaluated on a pool of
// threads (one CostWorkspace per thread). Returns the best decision vector with its cost
// breakdown, the history and the bookkeeping that results files and reports need.
//
// What the planner adds to the bare engines (see docs/algorithms.md):
//  - the search box is the path model's bounds, and the engine is seeded with the path model's
//    initial guess (the polyline through the imposed poses) unless told otherwise;
//  - planner defaults that override an engine default for this problem (planner_defaults);
//  - PSO's max_iterations (its inertia schedule) is derived from the budget when not overridden;
//  - the evaluation budget is never exceeded: a batch that would take the count over
//    max_evaluations is not evaluated (the engines' own check allows an overshoot of one batch);
//  - evaluations_to_first_feasible counts candidates in the engine's candidate-id order, so it is
//    exact and independent of the thread count.
// The cost ranked is the scenario's cost, evaluate(model, x).total (which also penalises paths
// that may tunnel through an obstacle between samples, see docs/cost.md).
// Determinism: every cost is a pure function of x and the engines process costs in id order, so
// the same options give a bit-identical PlanResult (apart from timings) for any thread count.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/batch_runner.hpp"
#include "trajswarm/planning/plan_defaults.hpp"
#include "trajswarm/planning/run_request.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm {

// The run (run_request.hpp) and how to carry it out in this process.
struct PlanOptions : RunRequest {
    std::size_t threads = 1;
    bool use_initial_guess = true;  // seed the engine with the path model's initial guess
    // Checked after every iteration: once set, the run stops with StopReason::cancelled and
    // returns the best of the completed iterations (a caller's SIGINT, say). Not owned.
    const std::atomic<bool>* stop = nullptr;
};

// The outcome of a run, as plain data: also what a distributed run reports, so that the files
// written from it do not depend on how it was obtained.
struct PlanResult {
    RunRequest run;  // the run as it was asked: engine, seed, overrides, budget
    std::vector<std::pair<std::string, double>> parameters;  // resolved, in documented order
    std::size_t threads = 1;
    std::vector<double> x;  // best decision vector (empty if nothing was evaluated)
    CostBreakdown cost;     // its breakdown, re-evaluated from x
    // The optimiser's best cost: what it ranked. Equals cost.total bit for bit (the cost is a
    // pure function of x); kept to show that the re-evaluation reproduces it.
    double best_cost = 0.0;
    StopReason stop_reason = StopReason::none;
    std::uint64_t iterations = 0;
    std::uint64_t evaluations = 0;
    // 1-based position, in candidate-id order, of the first feasible candidate; -1 if none.
    std::int64_t evaluations_to_first_feasible = -1;
    double wall_seconds = 0.0;        // of the optimisation loop
    double evaluation_seconds = 0.0;  // inside the cost, summed over threads
    std::vector<IterationRecord> history;
};

// Adapts CostModel/CostWorkspace to the runner: one object per thread, owning its workspace.
// The cost of x is evaluate(model, x).total; x must have model.dimension() entries (Error
// otherwise; the bounds are the optimiser's job). Optionally records the candidates whose
// breakdown is feasible into `feasible_log` while `logging` is set (used to find the first one).
class CostModelEvaluator : public CandidateEvaluator {
  public:
    explicit CostModelEvaluator(const CostModel& model,
                                std::vector<std::vector<double>>* feasible_log = nullptr,
                                const std::atomic<bool>* logging = nullptr);
    double evaluate(const std::vector<double>& x) override;
    const CostBreakdown& last_breakdown() const { return last_; }

  private:
    const CostModel& model_;
    CostWorkspace workspace_;
    CostBreakdown last_;
    std::vector<std::vector<double>>* feasible_log_;
    const std::atomic<bool>* logging_;
};

// Runs one optimisation. Throws Error for bad options (unknown algorithm or parameter, threads
// 0, an invalid budget, a budget with neither max_evaluations, max_iterations, max_wall_seconds
// nor a stall rule, or a max_evaluations smaller than the engine's first batch). `progress` is
// called after every completed iteration on the calling thread.
PlanResult plan(const CostModel& model, const PlanOptions& options,
                const ProgressCallback& progress = nullptr);

}  // namespace trajswarm
