#pragma once
// Ask/tell interface shared by the metaheuristics (GA, PSO, SA, CMA-ES), their parameters and the
// evaluation budget that decides when a run stops. The engines are made by name through
// algorithms/algorithm_registry.hpp.
//
// Modelled on pagmo2's habits: every algorithm sits behind one interface, parallelism stays out of
// the algorithms (they never see a thread or a transport, the caller evaluates the candidates
// wherever it likes) and a seed makes a run reproducible bit for bit.
//
// Protocol:
//  - ask() returns the candidates of the current iteration that still lack a cost. Calling it again
//    before all costs are told returns the same pending candidates (minus those already told), so a
//    lost batch can simply be re-sent. Candidate ids are unique over the life of the engine.
//  - tell(ids, costs) accepts costs in any order and in any number of parts. Once every candidate
//  of
//    the iteration has a cost, the engine advances by processing them in candidate-id order, so the
//    result never depends on the order or grouping of the tells.
//     * NaN costs are treated as +inf (an infeasible / failed evaluation).
//     * An id that was never handed out throws Error (and nothing of that call is applied).
//     * A repeated id (already told, or from an earlier iteration) is ignored: the first cost wins.
//  - serialize() captures everything (parameters, RNG state, population, pending batch and the
//    costs already told for it); Optimizer::restore() rebuilds an engine that continues
//    bit-identically.
//  - The four engines never finish on their own: ask() is only empty if the engine is finished,
//    which none of them currently is. Stopping is the Budget's job (check_stop below).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/random.hpp"
#include "trajswarm/core/snapshot_archive.hpp"

namespace trajswarm {

struct Candidate {
    std::uint64_t id = 0;
    std::vector<double> x;
};

// Box constraints of the search space. Valid when dimension >= 1, lower and upper have the same
// size, every bound is finite, lower[i] <= upper[i] and upper[i] - lower[i] is finite.
// lower[i] == upper[i] pins coordinate i.
struct Bounds {
    std::vector<double> lower;
    std::vector<double> upper;

    std::size_t dimension() const { return lower.size(); }
};

// Throws Error naming the first offending index.
void validate_bounds(const Bounds& bounds);

struct BestPoint {
    std::vector<double> x;  // empty until the first iteration completes
    double cost = std::numeric_limits<double>::infinity();
};

// One completed iteration. mean_cost averages the finite costs of the algorithm's current
// population (GA: population after replacement, PSO: current particle costs, SA: the neighbours
// just evaluated, CMA-ES: the generation just evaluated); +inf when none is finite.
struct IterationRecord {
    std::uint64_t iteration = 0;
    std::uint64_t evaluations = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    double mean_cost = std::numeric_limits<double>::infinity();
};

// Parameter overrides by name; every algorithm documents its names, defaults and ranges.
using AlgorithmParameters = std::map<std::string, double>;

struct ParameterSpec {
    const char* name;
    double default_value;
    double min_value;  // inclusive
    double max_value;  // inclusive
    bool integer;
    const char* description;
};

class Optimizer {
  public:
    virtual ~Optimizer() = default;
    Optimizer(const Optimizer&) = delete;
    Optimizer& operator=(const Optimizer&) = delete;

    std::vector<Candidate> ask();
    // The same into `batch`, reusing its storage: once it has held a batch of this size and
    // dimension, asking allocates nothing (the runners' hot loop).
    void ask(std::vector<Candidate>& batch);
    void tell(const std::vector<std::uint64_t>& ids, const std::vector<double>& costs);

    // Makes x one member of the initial population (GA: member 0, PSO: particle 0, CMA-ES: the
    // first mean and candidate 0) or the SA start point. Only before the first ask(); x must have
    // the bounds' dimension and lie within them.
    void set_initial_guess(const std::vector<double>& x);

    const BestPoint& best() const { return best_; }
    std::uint64_t iteration() const { return iteration_; }      // completed iterations
    std::uint64_t evaluations() const { return evaluations_; }  // costs received (incl. partial)
    // Completed iterations since the best cost last strictly decreased (or since the start).
    std::uint64_t iterations_without_improvement() const {
        return iteration_ - last_improvement_iteration_;
    }
    const std::vector<IterationRecord>& history() const { return history_; }

    const std::string& name() const { return algorithm_; }  // "ga", "pso", "sa" or "cmaes"
    const Bounds& bounds() const { return bounds_; }
    std::size_t dimension() const { return bounds_.dimension(); }
    std::uint64_t seed() const { return seed_; }
    // Resolved parameters (defaults merged with overrides) in the algorithm's documented order.
    std::vector<std::pair<std::string, double>> parameters() const { return parameters_; }
    virtual bool finished() const { return false; }

    std::vector<std::uint8_t> serialize() const;
    // The same snapshot appended to `writer` (no intermediate buffer).
    void write_snapshot(ByteWriter& writer) const;
    // Throws Error on a snapshot that is truncated, corrupt or of an unknown algorithm.
    static std::unique_ptr<Optimizer> restore(const std::vector<std::uint8_t>& bytes);
    // The same, the engine made by `make` (algorithm, bounds, seed, resolved parameters of the
    // snapshot) instead of the registry: for engines composed outside optim/ (the planner's
    // coarse-to-fine stages, planning/coarse_to_fine.hpp).
    using Factory = std::function<std::unique_ptr<Optimizer>(
        const std::string& algorithm, const Bounds& bounds, std::uint64_t seed,
        const AlgorithmParameters& parameters)>;
    static std::unique_ptr<Optimizer> restore(const std::vector<std::uint8_t>& bytes,
                                              const Factory& make);

  protected:
    // Validates bounds and overrides against specs (throws Error naming the culprit).
    Optimizer(std::string algorithm, Bounds bounds, std::uint64_t seed,
              const std::vector<ParameterSpec>& specs, const AlgorithmParameters& overrides);
    // An engine with typed parameters (algorithms/typed_parameters.hpp) passes its resolved
    // name=value list, typed_parameter_list(parameters). Validates the bounds.
    Optimizer(std::string algorithm, Bounds bounds, std::uint64_t seed,
              std::vector<std::pair<std::string, double>> resolved_parameters);

    // The resolved value of a parameter by name (for compositions without a typed struct).
    double parameter(const std::string& name) const;
    Random& random() { return random_; }
    bool has_initial_guess() const { return !initial_guess_.empty(); }
    const std::vector<double>& initial_guess() const { return initial_guess_; }

    // Fills points with the next batch to evaluate; every point must lie within the bounds. points
    // arrives holding earlier iterations' buffers (any count, sizes and contents): resize it and
    // its points, and write every coordinate, so that the buffers are reused.
    virtual void propose(std::vector<std::vector<double>>& points) = 0;
    // Consumes the costs of the batch proposed last (costs[i] belongs to batch[i], id order, NaN
    // already mapped to +inf) and returns the population mean cost for the history.
    virtual double absorb(const std::vector<Candidate>& batch,
                          const std::vector<double>& costs) = 0;
    // The engine's own state, listed once for both directions of a snapshot: writes the fields
    // when archive writes, reads them back (and checks them) when it reads
    // (snapshot_archive.hpp). Called after the base's fields.
    virtual void snapshot_fields(SnapshotArchive& archive) = 0;

  private:
    void complete_iteration();
    // The base's state in the snapshot, after the header (the same list for both directions).
    void base_fields(SnapshotArchive& archive);

    std::string algorithm_;
    Bounds bounds_;
    std::uint64_t seed_;
    std::vector<std::pair<std::string, double>> parameters_;
    Random random_;
    std::vector<double> initial_guess_;

    bool started_ = false;
    std::uint64_t next_id_ = 0;
    std::uint64_t iteration_ = 0;
    std::uint64_t evaluations_ = 0;
    std::uint64_t last_improvement_iteration_ = 0;
    BestPoint best_;
    std::vector<IterationRecord> history_;

    std::vector<Candidate> pending_;
    std::vector<double> pending_costs_;
    std::vector<std::uint8_t> pending_told_;
    std::size_t pending_told_count_ = 0;
    // propose()'s output. Its point buffers are swapped into pending_ and back when the iteration
    // completes, so that steady-state iterations allocate nothing.
    std::vector<std::vector<double>> proposal_;
};

// When a run stops. Counts apply to the optimiser's totals (a restored engine continues towards the
// same budget); wall time is per run. Zero (or +inf for seconds) means unlimited, target_cost
// -inf means no target. All are checked between iterations, so max_evaluations can be overshot by
// less than one batch.
struct Budget {
    std::uint64_t max_evaluations = 0;
    std::uint64_t max_iterations = 0;
    double max_wall_seconds = 0.0;
    double target_cost = -std::numeric_limits<double>::infinity();  // stop once best <= target
    std::uint64_t stall_iterations = 0;  // stop after this many iterations without improvement
};

// Throws Error for a negative or NaN max_wall_seconds or a NaN target_cost.
void validate_budget(const Budget& budget);

enum class StopReason {
    none,  // keep going
    target_cost,
    max_evaluations,
    max_iterations,
    stall,
    max_wall_seconds,
    cancelled,  // set by the runner from its cancel flag
    finished,   // the optimiser had nothing more to ask
};

const char* to_string(StopReason reason);

// First reason that applies, in the enum's order (target_cost first, so reaching the target is
// reported as success even when another limit is hit at the same time).
StopReason check_stop(const Budget& budget, const Optimizer& optimizer, double elapsed_seconds);

// The excursion case of reflect_into_bounds below: value outside [low, high], or NaN.
double reflect_excursion_into_bounds(double value, double low, double high);

// Reflects value into [low, high] (mirror at the bounds, repeatedly for far excursions); infinite
// values clamp to the nearer bound and NaN maps to low. Shared bound handling of the engines,
// called per coordinate: the usual in-bounds case is inline.
inline double reflect_into_bounds(double value, double low, double high) {
    if (value >= low && value <= high) {  // false for NaN
        return value;
    }
    return reflect_excursion_into_bounds(value, low, high);
}

// Mean of the finite entries; +inf when there is none.
double mean_of_finite(const std::vector<double>& values);

}  // namespace trajswarm
