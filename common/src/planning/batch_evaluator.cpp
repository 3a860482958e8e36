#include "trajswarm/planning/batch_evaluator.hpp"

#include <chrono>

#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point from) {
    return std::chrono::duration<double>(Clock::now() - from).count();
}

}  // namespace

BatchEvaluator::BatchEvaluator(std::size_t threads) {
    if (threads < 1) {
        throw Error("batch evaluator: thread count must be at least 1");
    }
    clocks_.resize(threads);
    workers_.reserve(threads - 1);
    for (std::size_t t = 1; t < threads; ++t) {
        workers_.emplace_back([this, t] { worker_loop(t); });
    }
}

BatchEvaluator::~BatchEvaluator() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        shutting_down_ = true;
    }
    start_.notify_all();
    for (std::thread& worker : workers_) {
        worker.join();
    }
}

double BatchEvaluator::busy_seconds() const {
    double total = 0.0;
    for (const ThreadClock& clock : clocks_) {
        total += clock.seconds;
    }
    return total;
}

void BatchEvaluator::reset_clocks() {
    for (ThreadClock& clock : clocks_) {
        clock.seconds = 0.0;
    }
}

std::exception_ptr BatchEvaluator::run_erased(std::size_t count, ErasedTask task, void* context,
                                              const std::atomic<bool>* cancel) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        count_ = count;
        task_ = task;
        context_ = context;
        cancel_ = cancel;
        failure_ = nullptr;
        next_.store(0, std::memory_order_relaxed);
        abort_.store(false, std::memory_order_relaxed);
        busy_ = workers_.size();
        ++generation_;
    }
    start_.notify_all();
    work(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
    return failure_;
}

void BatchEvaluator::worker_loop(std::size_t thread) {
    std::uint64_t seen = 0;
    for (;;) {
        {
            std::unique_lock<std::mutex> lock(mutex_);
            start_.wait(lock, [&] { return shutting_down_ || generation_ != seen; });
            if (shutting_down_) {
                return;
            }
            seen = generation_;
        }
        work(thread);
        std::lock_guard<std::mutex> lock(mutex_);
        if (--busy_ == 0) {
            done_.notify_one();
        }
    }
}

void BatchEvaluator::work(std::size_t thread) {
    double& seconds = clocks_[thread].seconds;
    for (;;) {
        if (abort_.load(std::memory_order_relaxed) ||
            (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed))) {
            return;
        }
        const std::size_t index = next_.fetch_add(1, std::memory_order_relaxed);
        if (index >= count_) {
            return;
        }
        const Clock::time_point started = Clock::now();
        try {
            task_(context_, thread, index);
            seconds += seconds_since(started);
        } catch (...) {
            seconds += seconds_since(started);
            std::lock_guard<std::mutex> lock(mutex_);
            if (!failure_) {
                failure_ = std::current_exception();
            }
            abort_.store(true, std::memory_order_relaxed);
            return;
        }
    }
}

}  // namespace trajswarm
