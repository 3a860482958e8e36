#include "support/shutdown_signal.hpp"

#include <pthread.h>

#include <ctime>

namespace trajswarm::coordinator {
namespace {

sigset_t shutdown_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    return set;
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
    const sigset_t set = shutdown_signals();
    pthread_sigmask(SIG_BLOCK, &set, &previous_mask_);
    waiter_ = std::thread([this] {
        const sigset_t wanted = shutdown_signals();
        const timespec period{0, 100'000'000};
        while (!closing_.load()) {
            const int received = sigtimedwait(&wanted, nullptr, &period);
            if (received > 0) {
                signal_.store(received);
                requested_.store(true);
            }
        }
    });
}

ShutdownSignal::~ShutdownSignal() {
    closing_.store(true);
    waiter_.join();
    pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
}

}  // namespace trajswarm::coordinator
