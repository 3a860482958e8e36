#include "trajswarm/planning/batch_runner.hpp"

#include <chrono>
#include <exception>

#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/batch_evaluator.hpp"

namespace trajswarm {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
}

}  // namespace

BatchRunner::BatchRunner(std::size_t threads) {
    if (threads < 1) {
        throw Error("BatchRunner: thread count must be at least 1");
    }
    pool_ = std::make_unique<BatchEvaluator>(threads);
}

BatchRunner::~BatchRunner() = default;

std::size_t BatchRunner::thread_count() const {
    return pool_->thread_count();
}

RunResult BatchRunner::run(Optimizer& optimizer, const Budget& budget,
                           const EvaluatorFactory& make_evaluator, const ProgressCallback& progress,
                           std::atomic<bool>* cancel) {
    validate_budget(budget);
    if (!make_evaluator) {
        throw Error("BatchRunner::run: no evaluator factory given");
    }
    const Clock::time_point started = Clock::now();
    const std::size_t threads = thread_count();
    std::vector<std::unique_ptr<CandidateEvaluator>> owned_evaluators;
    std::vector<CandidateEvaluator*> evaluators;
    for (std::size_t t = 0; t < threads; ++t) {
        owned_evaluators.push_back(make_evaluator());
        if (!owned_evaluators.back()) {
            throw Error("BatchRunner::run: the evaluator factory returned null");
        }
        evaluators.push_back(owned_evaluators.back().get());
    }
    pool_->reset_clocks();

    const std::uint64_t iterations_before = optimizer.iteration();
    const std::uint64_t evaluations_before = optimizer.evaluations();
    RunResult result;
    std::vector<double> costs;
    std::vector<std::uint8_t> done;
    std::vector<std::uint64_t> told_ids;
    std::vector<double> told_costs;
    std::vector<Candidate> batch;  // reused: asking allocates nothing after the first batches
    for (;;) {
        result.reason = check_stop(budget, optimizer, seconds_between(started, Clock::now()));
        if (result.reason != StopReason::none) {
            break;
        }
        if (cancel != nullptr && cancel->load()) {
            result.reason = StopReason::cancelled;
            break;
        }
        optimizer.ask(batch);
        if (batch.empty()) {
            result.reason = StopReason::finished;
            break;
        }
        costs.assign(batch.size(), 0.0);
        done.assign(batch.size(), 0);
        auto evaluate_candidate = [&](std::size_t thread, std::size_t index) {
            costs[index] = evaluators[thread]->evaluate(batch[index].x);
            done[index] = 1;
        };
        const std::exception_ptr failure = pool_->run(batch.size(), evaluate_candidate, cancel);

        told_ids.clear();
        told_costs.clear();
        for (std::size_t i = 0; i < batch.size(); ++i) {
            if (done[i]) {
                told_ids.push_back(batch[i].id);
                told_costs.push_back(costs[i]);
            }
        }
        optimizer.tell(told_ids, told_costs);
        if (failure) {
            std::rethrow_exception(failure);
        }
        if (told_ids.size() < batch.size()) {
            result.reason = StopReason::cancelled;
            break;
        }
        if (progress) {
            RunProgress report;
            report.iteration = optimizer.iteration();
            report.evaluations = optimizer.evaluations();
            report.best_cost = optimizer.best().cost;
            report.elapsed_seconds = seconds_between(started, Clock::now());
            const double run_evaluations =
                static_cast<double>(optimizer.evaluations() - evaluations_before);
            report.evaluations_per_second =
                report.elapsed_seconds > 0.0 ? run_evaluations / report.elapsed_seconds : 0.0;
            progress(report);
        }
    }
    result.wall_seconds = seconds_between(started, Clock::now());
    result.evaluation_seconds = pool_->busy_seconds();
    result.iterations = optimizer.iteration() - iterations_before;
    result.evaluations = optimizer.evaluations() - evaluations_before;
    return result;
}

}  // namespace trajswarm
