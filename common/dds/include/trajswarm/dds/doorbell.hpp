#pragma once
// Doorbell: wakes one waiting thread when any of several readers queued a sample. Pass
// `[&bell] { bell.ring(); }` as each Reader's on_arrival (it runs on Fast DDS's listener
// threads), then wait() and drain every reader: one wait covers them all, so a loop can sleep as
// long as it has nothing else to do instead of polling each queue.
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace trajswarm::dds {

class Doorbell {
  public:
    void ring() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            rung_ = true;
        }
        rang_.notify_one();
    }

    // Returns once rung since the previous wait() returned (at once if it was), or after
    // `timeout`; true if rung. Rings during the wait are one ring.
    bool wait(std::chrono::milliseconds timeout) {
        std::unique_lock<std::mutex> lock(mutex_);
        const bool rung = rang_.wait_for(lock, timeout, [&] { return rung_; });
        rung_ = false;
        return rung;
    }

  private:
    std::mutex mutex_;
    std::condition_variable rang_;
    bool rung_ = false;
};

}  // namespace trajswarm::dds
