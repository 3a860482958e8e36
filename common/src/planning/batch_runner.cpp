#include "trajswarm/planning/batch_runner.hpp"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
}

}  // namespace

// Persistent workers plus the calling thread share one batch at a time; indices are handed out by
// an atomic counter so that slow candidates do not leave threads idle.
struct BatchRunner::Pool {
    explicit Pool(std::size_t threads) : clocks(threads) {
        workers.reserve(threads - 1);
        for (std::size_t t = 1; t < threads; ++t) {
            workers.emplace_back([this, t] { worker_loop(t); });
        }
    }

    ~Pool() {
        {
            std::lock_guard<std::mutex> lock(mutex);
            shutting_down = true;
        }
        start_signal.notify_all();
        for (std::thread& worker : workers) {
            worker.join();
        }
    }

    std::size_t thread_count() const { return workers.size() + 1; }

    // Evaluates every candidate it can (all, unless cancelled or an evaluator throws); done[i]
    // marks the costs that were computed. Returns the first exception thrown by an evaluator.
    std::exception_ptr evaluate(const std::vector<Candidate>& candidates,
                                std::vector<double>& costs, std::vector<std::uint8_t>& done,
                                const std::vector<CandidateEvaluator*>& thread_evaluators,
                                std::atomic<bool>* cancel_flag) {
        {
            std::lock_guard<std::mutex> lock(mutex);
            batch = &candidates;
            batch_costs = costs.data();
            batch_done = done.data();
            evaluators = &thread_evaluators;
            cancel = cancel_flag;
            failure = nullptr;
            next_index.store(0, std::memory_order_relaxed);
            abort.store(false, std::memory_order_relaxed);
            busy_workers = workers.size();
            ++generation;
        }
        start_signal.notify_all();
        work(0);
        std::unique_lock<std::mutex> lock(mutex);
        done_signal.wait(lock, [this] { return busy_workers == 0; });
        return failure;
    }

    void worker_loop(std::size_t thread) {
        std::uint64_t seen_generation = 0;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mutex);
                start_signal.wait(lock,
                                  [&] { return shutting_down || generation != seen_generation; });
                if (shutting_down) {
                    return;
                }
                seen_generation = generation;
            }
            work(thread);
            std::lock_guard<std::mutex> lock(mutex);
            if (--busy_workers == 0) {
                done_signal.notify_one();
            }
        }
    }

    void work(std::size_t thread) {
        CandidateEvaluator& evaluator = *(*evaluators)[thread];
        const std::size_t count = batch->size();
        double& seconds = clocks[thread].seconds;
        for (;;) {
            if (abort.load(std::memory_order_relaxed) ||
                (cancel != nullptr && cancel->load(std::memory_order_relaxed))) {
                return;
            }
            const std::size_t index = next_index.fetch_add(1, std::memory_order_relaxed);
            if (index >= count) {
                return;
            }
            const Clock::time_point started = Clock::now();
            try {
                const double cost = evaluator.evaluate((*batch)[index].x);
                seconds += seconds_between(started, Clock::now());
                batch_costs[index] = cost;
                batch_done[index] = 1;
            } catch (...) {
                seconds += seconds_between(started, Clock::now());
                std::lock_guard<std::mutex> lock(mutex);
                if (!failure) {
                    failure = std::current_exception();
                }
                abort.store(true, std::memory_order_relaxed);
                return;
            }
        }
    }

    // One cache line per thread so that the clocks do not share lines.
    struct alignas(64) ThreadClock {
        double seconds = 0.0;
    };

    std::vector<std::thread> workers;
    std::vector<ThreadClock> clocks;
    std::mutex mutex;
    std::condition_variable start_signal;
    std::condition_variable done_signal;
    std::uint64_t generation = 0;
    std::size_t busy_workers = 0;
    bool shutting_down = false;

    // The batch being evaluated; written under the mutex before generation is bumped.
    const std::vector<Candidate>* batch = nullptr;
    double* batch_costs = nullptr;
    std::uint8_t* batch_done = nullptr;
    const std::vector<CandidateEvaluator*>* evaluators = nullptr;
    std::atomic<bool>* cancel = nullptr;
    std::exception_ptr failure;
    std::atomic<std::size_t> next_index{0};
    std::atomic<bool> abort{false};
};

BatchRunner::BatchRunner(std::size_t threads) {
    if (threads < 1) {
        throw Error("BatchRunner: thread count must be at least 1");
    }
    pool_ = std::make_unique<Pool>(threads);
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
    for (auto& clock : pool_->clocks) {
        clock.seconds = 0.0;
    }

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
        const std::exception_ptr failure = pool_->evaluate(batch, costs, done, evaluators, cancel);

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
    for (const auto& clock : pool_->clocks) {
        result.evaluation_seconds += clock.seconds;
    }
    result.iterations = optimizer.iteration() - iterations_before;
    result.evaluations = optimizer.evaluations() - evaluations_before;
    return result;
}

}  // namespace trajswarm
