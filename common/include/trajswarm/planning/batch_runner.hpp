#pragma once
// In-process driver of an ask/tell Optimizer on BatchEvaluator's pool of threads, for evaluators
// other than the scenario's cost (tests, benchmarks against pagmo). Loop: check budget and cancel
// flag -> ask -> evaluate the batch on the pool -> tell -> progress callback.
//
// Determinism: each thread has its own evaluator (and so its own workspace), candidates are
// handed out dynamically but every cost depends only on its x, and the optimiser processes costs
// in candidate-id order. So for evaluators that are pure functions of x the run is bit-identical
// for any thread count.
//
// Cancellation: the flag is polled between iterations and before every evaluation. A batch cut
// short is not lost: the costs already computed are told (the optimiser keeps the rest pending),
// so a later run() or ask() continues exactly where this one stopped. The same holds when an
// evaluator throws: the computed costs are told, then the first exception is rethrown.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

class BatchEvaluator;

class CandidateEvaluator {
  public:
    virtual ~CandidateEvaluator() = default;
    // Cost of x (lower is better; NaN counts as +inf). Called from one thread at a time per object.
    virtual double evaluate(const std::vector<double>& x) = 0;
};

// Called once per pool thread at the start of every run(), on the calling thread.
using EvaluatorFactory = std::function<std::unique_ptr<CandidateEvaluator>()>;

struct RunProgress {
    std::uint64_t iteration = 0;    // optimiser's completed iterations
    std::uint64_t evaluations = 0;  // optimiser's total evaluations
    double best_cost = 0.0;
    double evaluations_per_second = 0.0;  // over this run
    double elapsed_seconds = 0.0;         // since this run started
};

using ProgressCallback = std::function<void(const RunProgress&)>;

struct RunResult {
    StopReason reason = StopReason::none;
    double wall_seconds = 0.0;
    // Time spent inside CandidateEvaluator::evaluate, summed over threads. With N threads,
    // N * wall_seconds - evaluation_seconds bounds the runner's overhead (plus idle time).
    double evaluation_seconds = 0.0;
    std::uint64_t iterations = 0;   // completed during this run
    std::uint64_t evaluations = 0;  // told during this run
};

class BatchRunner {
  public:
    // threads >= 1 (Error otherwise). The calling thread is one of them: threads - 1 workers are
    // started here and live until destruction.
    explicit BatchRunner(std::size_t threads);
    ~BatchRunner();
    BatchRunner(const BatchRunner&) = delete;
    BatchRunner& operator=(const BatchRunner&) = delete;

    std::size_t thread_count() const;

    // Runs until the budget (validated, Error if invalid) or the cancel flag stops it, or the
    // optimiser asks for nothing. Not re-entrant: one run() at a time per runner.
    RunResult run(Optimizer& optimizer, const Budget& budget,
                  const EvaluatorFactory& make_evaluator,
                  const ProgressCallback& progress = nullptr, std::atomic<bool>* cancel = nullptr);

  private:
    std::unique_ptr<BatchEvaluator> pool_;
};

}  // namespace trajswarm
