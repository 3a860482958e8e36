#pragma once
// One planning run as a transport-free state machine: the optimiser plus the planner's rules
// around it. The in-process planner and the distributed coordinator both drive a PlanSession, so
// the same description and the same costs give the same result by construction, whoever evaluates
// the candidates and in whatever order or grouping the results arrive.
//
// Loop: pending() -> evaluate those candidates anywhere -> tell(ids, results) -> ... until
// stopped(). What the session adds to the bare optimiser (the rules of planner.hpp):
//  - parameters are resolved with resolve_parameters (planner defaults, overrides, PSO's
//    max_iterations from the budget); the engine is seeded with the initial guess if one is given;
//  - on a path richer than coarse_control_points (and with the path in the spec), the engine is
//    the coarse-to-fine composition of make_plan_optimizer (coarse_to_fine.hpp);
//  - the evaluation budget is never exceeded: an iteration whose batch would take the count over
//    max_evaluations is not handed out (stop reason max_evaluations);
//  - results are buffered until the whole iteration is known and only then told to the optimiser
//    (in candidate-id order), so a cancelled or interrupted iteration leaves no trace;
//  - after every completed iteration check_stop(budget, optimiser, elapsed) decides whether to go
//    on; evaluations_to_first_feasible and the best breakdown are tracked in candidate-id order.
//  - serialize()/restore() capture the optimiser snapshot and all of the above, so a restarted
//    coordinator continues bit-identically. The wall-time rule is the only one that depends on
//    the clock: the session stores the elapsed time last passed in, and a restored session's
//    caller continues counting from elapsed_seconds().
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/run_request.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm {

// Everything a run depends on, independent of any CostModel: the run (run_request.hpp; its
// budget must set at least one stop rule) and what a coordinator knows from the scenario it
// validated (the bounds and the initial guess).
struct PlanSessionSpec : RunRequest {
    Bounds bounds;                      // the search box (search_bounds(path))
    std::vector<double> initial_guess;  // empty: the engine starts without one
    // The path the decision vector describes (model.path().spec()): lets a rich path start with
    // a coarse stage (coarse_to_fine.hpp). Without it the engine runs alone.
    bool has_path = false;
    PathSpec path;
};

class PlanSession {
  public:
    // Throws Error for an unknown algorithm or parameter, an invalid budget or one with no stop
    // rule, a bad initial guess, or a max_evaluations smaller than the engine's first batch.
    explicit PlanSession(const PlanSessionSpec& spec);
    ~PlanSession();
    PlanSession(const PlanSession&) = delete;
    PlanSession& operator=(const PlanSession&) = delete;

    // Throws Error on a truncated or corrupt snapshot.
    static std::unique_ptr<PlanSession> restore(const std::vector<std::uint8_t>& bytes);
    std::vector<std::uint8_t> serialize() const;
    // The same snapshot appended to `writer`: the optimiser's goes in place, not via a copy.
    void write_snapshot(ByteWriter& writer) const;

    // The current iteration's candidates that still lack a result, in id order; empty once
    // stopped.
    std::vector<Candidate> pending() const;
    // The whole current iteration, told or not (empty once stopped).
    const std::vector<Candidate>& iteration_candidates() const { return batch_; }

    // Called with the complete iteration's results (ids ascending, results[k] for ids[k]) before
    // they are told to the optimiser; may correct results in place (the coordinator re-evaluates
    // claims that would become the best, best_claims.hpp).
    using IterationCheck =
        std::function<void(const std::vector<std::uint64_t>& ids, std::vector<CostBreakdown>&)>;

    // Records results, in any number of parts: the session is the one place the current
    // iteration's results wait until it is complete. results[k].total is the cost of ids[k] (NaN
    // counts as +inf). Ids of the current iteration that were already told, and ids of earlier
    // iterations, are ignored; an id that was never handed out throws Error (nothing of the call
    // is applied). When the iteration becomes complete, `check` (if any) sees it, it is told to
    // the optimiser and the stop rules are applied with `elapsed_seconds` (the run's wall time so
    // far). Returns true if this call completed an iteration. Ignored (returns false) once
    // stopped.
    bool tell(const std::vector<std::uint64_t>& ids, const std::vector<CostBreakdown>& results,
              double elapsed_seconds, const IterationCheck& check = nullptr);

    // Applies the wall-time rule between results (e.g. while waiting for workers). Returns the
    // stop reason (none: keep going).
    StopReason check_wall_time(double elapsed_seconds);
    // Stops now with StopReason::cancelled; results of the current iteration are discarded.
    void cancel();

    bool stopped() const { return stop_reason_ != StopReason::none; }
    StopReason stop_reason() const { return stop_reason_; }

    const PlanSessionSpec& spec() const { return spec_; }
    const Optimizer& optimizer() const { return *optimizer_; }
    std::uint64_t iteration() const { return optimizer_->iteration(); }
    std::uint64_t evaluations() const { return optimizer_->evaluations(); }
    // The breakdown reported with optimizer().best(); valid once has_best().
    bool has_best() const { return has_best_; }
    const CostBreakdown& best_breakdown() const { return best_breakdown_; }
    // 1-based position, in candidate-id order, of the first feasible candidate; -1 if none yet.
    std::int64_t evaluations_to_first_feasible() const { return first_feasible_; }
    // The elapsed time last passed to tell()/check_wall_time() (kept across restore()).
    double elapsed_seconds() const { return elapsed_seconds_; }

  private:
    struct Restoring {};
    explicit PlanSession(Restoring) {}
    void snapshot_fields(SnapshotArchive& archive, std::map<std::uint64_t, CostBreakdown>& told);
    void start_next_iteration();
    void complete_iteration(double elapsed_seconds, const IterationCheck& check);

    PlanSessionSpec spec_;
    std::unique_ptr<Optimizer> optimizer_;
    std::vector<Candidate> batch_;                 // the current iteration (from ask())
    std::map<std::uint64_t, CostBreakdown> told_;  // results received for batch_
    StopReason stop_reason_ = StopReason::none;
    bool has_best_ = false;
    CostBreakdown best_breakdown_;
    std::int64_t first_feasible_ = -1;
    double elapsed_seconds_ = 0.0;
};

}  // namespace trajswarm
