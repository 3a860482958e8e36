#pragma once
// SIGINT/SIGTERM as a flag, without a global: the constructor blocks both signals in the calling
// thread (so create it in main() before any other thread, DDS's included, starts: threads inherit
// the mask) and a helper thread waits for them with sigtimedwait. The destructor restores the
// previous mask.
#include <signal.h>

#include <atomic>
#include <thread>

namespace trajswarm::coordinator {

class ShutdownSignal {
  public:
    ShutdownSignal();
    ~ShutdownSignal();
    ShutdownSignal(const ShutdownSignal&) = delete;
    ShutdownSignal& operator=(const ShutdownSignal&) = delete;

    // Set once SIGINT or SIGTERM arrived (or request() was called).
    const std::atomic<bool>& flag() const { return requested_; }
    bool requested() const { return requested_.load(); }
    void request() { requested_.store(true); }
    // The signal received (0 if none).
    int signal_number() const { return signal_.load(); }

  private:
    sigset_t previous_mask_;
    struct sigaction previous_int_ {};
    struct sigaction previous_term_ {};
    std::atomic<bool> requested_{false};
    std::atomic<bool> closing_{false};
    std::atomic<int> signal_{0};
    std::thread waiter_;
};

}  // namespace trajswarm::coordinator
