#pragma once
// The threads of in-process planning, in one place (pagmo calls this a batch fitness evaluator):
// a fixed pool that runs one task per candidate index, the calling thread being one of the pool's
// threads. Indices are handed out by an atomic counter, so slow candidates do not leave threads
// idle; each task gets its thread's index, so it can use that thread's own workspace and the
// result depends only on the candidate. The planner (plan(), with one CostWorkspace per thread)
// and BatchRunner (one CandidateEvaluator per thread) both run on it; the coordinator is its
// distributed case (workers over DDS instead of threads).
//
// Nothing is allocated per batch: the task is passed by reference, never copied.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace trajswarm {

class BatchEvaluator {
  public:
    // threads >= 1 (Error otherwise): threads - 1 are started here and live until destruction.
    explicit BatchEvaluator(std::size_t threads);
    ~BatchEvaluator();
    BatchEvaluator(const BatchEvaluator&) = delete;
    BatchEvaluator& operator=(const BatchEvaluator&) = delete;

    std::size_t thread_count() const { return clocks_.size(); }

    // Calls task(thread, index) for every index in [0, count), in any order and on any thread,
    // until all are done, `cancel` is set (polled before every index) or a task throws (the other
    // threads then take no new index). Returns the first exception thrown, null if none. Not
    // re-entrant.
    template <typename Task>
    std::exception_ptr run(std::size_t count, Task& task,
                           const std::atomic<bool>* cancel = nullptr) {
        return run_erased(
            count,
            [](void* context, std::size_t thread, std::size_t index) {
                (*static_cast<Task*>(context))(thread, index);
            },
            &task, cancel);
    }

    // Seconds spent inside tasks, summed over threads, since construction or the last reset.
    double busy_seconds() const;
    void reset_clocks();

  private:
    using ErasedTask = void (*)(void* context, std::size_t thread, std::size_t index);
    std::exception_ptr run_erased(std::size_t count, ErasedTask task, void* context,
                                  const std::atomic<bool>* cancel);
    void worker_loop(std::size_t thread);
    void work(std::size_t thread);

    struct alignas(64) ThreadClock {  // one cache line per thread
        double seconds = 0.0;
    };

    std::vector<ThreadClock> clocks_;
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable start_;
    std::condition_variable done_;
    std::uint64_t generation_ = 0;
    std::size_t busy_ = 0;
    bool shutting_down_ = false;
    // The batch being run; written under the mutex before generation_ is bumped.
    std::size_t count_ = 0;
    ErasedTask task_ = nullptr;
    void* context_ = nullptr;
    const std::atomic<bool>* cancel_ = nullptr;
    std::exception_ptr failure_;
    std::atomic<std::size_t> next_{0};
    std::atomic<bool> abort_{false};
};

}  // namespace trajswarm
