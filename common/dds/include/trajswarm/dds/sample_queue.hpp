#pragma once
// A thread-safe FIFO of received samples: Fast DDS's listener thread pushes, application threads
// pop. Keeps work (and especially writes, which can stall there) out of on_data_available.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

namespace trajswarm::dds {

template <typename T>
class SampleQueue {
  public:
    void push(T sample) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            samples_.push_back(std::move(sample));
        }
        arrived_.notify_one();
    }

    // The oldest sample, waiting up to `timeout` for one; nullopt on timeout.
    std::optional<T> pop(std::chrono::milliseconds timeout) {
        std::unique_lock<std::mutex> lock(mutex_);
        if (!arrived_.wait_for(lock, timeout, [&] { return !samples_.empty(); })) {
            return std::nullopt;
        }
        T sample = std::move(samples_.front());
        samples_.pop_front();
        return sample;
    }

    // Everything queued now, oldest first; does not wait.
    std::vector<T> drain() {
        std::lock_guard<std::mutex> lock(mutex_);
        std::vector<T> all(std::make_move_iterator(samples_.begin()),
                           std::make_move_iterator(samples_.end()));
        samples_.clear();
        return all;
    }

    std::size_t size() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return samples_.size();
    }

  private:
    mutable std::mutex mutex_;
    std::condition_variable arrived_;
    std::deque<T> samples_;
};

}  // namespace trajswarm::dds
