#pragma once
// The worker's evaluation threads. Batches are taken FIFO and their candidates handed out one at a
// time: every idle thread takes the next candidate of the oldest batch that still has some, so the
// threads stay busy across batch boundaries and a small batch does not leave threads idle while
// larger ones wait. Thread k always uses CachedProblem::workspaces[k]. Each cost is exactly
// evaluate(model, x, workspace) on the batch's own doubles, so it is bit-identical to an
// in-process evaluation whatever the thread count.
//
// A thread that runs out of candidates polls for the next batch for `idle_spin` before it sleeps,
// yielding its core to any other runnable thread between polls. Next to a coordinator that sends
// the next iteration's batches a fraction of a millisecond later, this keeps the core from going
// idle and saves the wake-up of a sleeping thread (on a virtual machine, of a halted vCPU):
// docs/benchmarks.md measures it. It costs at most `idle_spin` of polling after each batch.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <trajswarm_idl/trajswarm.h>

#include "workers/cached_problem.hpp"

namespace trajswarm::worker {

class EvaluationPool {
  public:
    static constexpr std::chrono::microseconds kMaxIdleSpin{1000000};
    // `idle_spin` if it is in [0, kMaxIdleSpin], else Error.
    static std::chrono::microseconds checked_idle_spin(std::chrono::microseconds idle_spin);

    // Receives each finished batch, on the pool thread that finished it: queue it and return.
    using Completion = std::function<void(trajswarm_idl::EvaluationBatch&&)>;

    // Cumulative over all threads since construction.
    struct Counters {
        std::uint64_t evaluations = 0;
        double busy_seconds = 0;  // summed wall time spent inside evaluate()
    };

    // threads >= 1 and idle_spin in [0, kMaxIdleSpin] (Error otherwise). Results carry
    // `worker_id`.
    EvaluationPool(std::size_t threads, std::string worker_id, Completion on_done,
                   std::chrono::microseconds idle_spin = std::chrono::microseconds{0});
    // Abandons queued batches, lets running candidates finish, joins the threads.
    ~EvaluationPool();
    EvaluationPool(const EvaluationPool&) = delete;
    EvaluationPool& operator=(const EvaluationPool&) = delete;

    std::size_t threads() const { return threads_.size(); }

    // Queues a batch behind the others. `problem` must be built with at least threads()
    // workspaces and the batch must fit it (triage_batch said kEvaluate). An empty batch completes
    // at once, on the calling thread.
    void submit(std::shared_ptr<CachedProblem> problem, trajswarm_idl::CandidateBatch batch);

    // Removes the queued batches none of whose candidates has started; returns how many.
    std::size_t discard_unstarted();
    // Batches submitted and neither completed nor discarded.
    std::size_t outstanding() const;
    // True once outstanding() is 0 (every completion has returned); false on timeout.
    bool wait_until_idle(std::chrono::milliseconds timeout);

    Counters counters() const;

    // What the idle threads did, for tests that assert behaviour rather than CPU or wall time
    // (which another process can steal): spins started after a batch, spins that ended because a
    // batch was queued, polls made while spinning, and waits that blocked (the thread slept).
    struct IdleCounters {
        std::uint64_t spins = 0;
        std::uint64_t spins_that_found_work = 0;
        std::uint64_t polls = 0;
        std::uint64_t sleeps = 0;
    };
    IdleCounters idle_counters() const;

  private:
    struct Job;
    void run_thread(std::size_t index);
    void finish(Job& job, std::unique_lock<std::mutex>& lock);
    // Returns after idle_spin_, or as soon as a batch is queued or the pool stops.
    void spin_until_queued() const;
    // Under mutex_, after every change of queue_: what spin_until_queued() polls.
    void publish_queue_size() { queued_.store(queue_.size(), std::memory_order_release); }

    const std::string worker_id_;
    const Completion on_done_;
    const std::chrono::microseconds idle_spin_;
    mutable std::mutex mutex_;
    std::condition_variable work_available_;
    std::condition_variable idle_;
    std::deque<std::shared_ptr<Job>> queue_;  // batches with candidates not yet handed out
    std::atomic<std::size_t> queued_{0};      // queue_.size(), readable without the mutex
    std::size_t outstanding_ = 0;
    std::uint64_t evaluations_ = 0;
    std::chrono::steady_clock::duration busy_{0};
    std::atomic<bool> stopping_{false};
    mutable std::atomic<std::uint64_t> spins_{0};
    mutable std::atomic<std::uint64_t> spins_that_found_work_{0};
    mutable std::atomic<std::uint64_t> polls_{0};
    std::atomic<std::uint64_t> sleeps_{0};
    std::vector<std::thread> threads_;
};

}  // namespace trajswarm::worker
