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

void ignore_nothing(int) {}

// SIG_IGN discards a signal at once: a job started in the background by a script would never
// see SIGINT. A handler (never run while the signal is blocked) keeps it pending for the waiter.
void catch_if_ignored(int signal_number, struct sigaction& previous) {
    sigaction(signal_number, nullptr, &previous);
    if (previous.sa_handler == SIG_IGN && (previous.sa_flags & SA_SIGINFO) == 0) {
        struct sigaction action {};
        action.sa_handler = ignore_nothing;
        sigemptyset(&action.sa_mask);
        sigaction(signal_number, &action, nullptr);
    }
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
    const sigset_t set = shutdown_signals();
    pthread_sigmask(SIG_BLOCK, &set, &previous_mask_);
    catch_if_ignored(SIGINT, previous_int_);
    catch_if_ignored(SIGTERM, previous_term_);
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
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
    pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
}

}  // namespace trajswarm::coordinator
