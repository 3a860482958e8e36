#pragma once
// How many remote endpoints are matched right now, updated from Fast DDS's listener thread and
// awaited by application threads. Matching is seen by each side separately: a writer that writes
// before it has matched a VOLATILE reader loses that sample for it, hence wait_for().
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>

namespace trajswarm::dds {

class MatchCounter {
  public:
    void update(int current_count) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            count_ = current_count > 0 ? static_cast<std::size_t>(current_count) : 0;
        }
        changed_.notify_all();
    }

    std::size_t count() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return count_;
    }

    // True once at least `count` endpoints are matched; false on timeout.
    bool wait_for(std::size_t count, std::chrono::milliseconds timeout) const {
        std::unique_lock<std::mutex> lock(mutex_);
        return changed_.wait_for(lock, timeout, [&] { return count_ >= count; });
    }

  private:
    mutable std::mutex mutex_;
    mutable std::condition_variable changed_;
    std::size_t count_ = 0;
};

}  // namespace trajswarm::dds
