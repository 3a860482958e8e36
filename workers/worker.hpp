#pragma once
// The worker process of the distributed planner (docs/protocol.md, "Worker"): joins a DDS domain,
// caches every Problem it discovers by request id (cost model plus one workspace per thread),
// evaluates the CandidateBatches assigned to it (or to anyone) on its own threads, FIFO, publishes
// one EvaluationBatch per batch and a WorkerStatus heartbeat. Workers may join or leave at any
// time: Problems are TRANSIENT_LOCAL, so a late joiner gets every live one.
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "trajswarm/dds/settings.hpp"

namespace trajswarm::worker {

struct WorkerOptions {
    dds::DdsSettings dds;
    std::string worker_id;    // empty: default_worker_id()
    std::size_t threads = 0;  // evaluation threads; 0: one per CPU it may run on, at most 256
    // How long an evaluation thread that finished its work polls for the next batch before it
    // sleeps (EvaluationPool); 0: it sleeps at once.
    std::chrono::microseconds idle_spin{1000};
    std::chrono::milliseconds heartbeat_period{500};
    // A batch whose Problem (request id and revision) is not cached waits this long, then is
    // dropped with a warning (the coordinator re-sends it after its deadline).
    std::chrono::milliseconds pending_timeout{5000};
    std::size_t max_pending_batches = 512;  // beyond this the oldest waiting batch is dropped
    // On stop: how long batches already started may take to finish and be published.
    std::chrono::milliseconds drain_timeout{3000};
    // On stop: how long to wait for readers to acknowledge the last evaluations and the disposal.
    std::chrono::milliseconds acknowledgement_timeout{2000};
};

// "<hostname>-<pid>".
std::string default_worker_id();

class Worker {
  public:
    // Validates the options (Error: empty or too long worker id, too many threads, idle_spin
    // outside [0, 1 s]), then creates the participant (dds::DdsError on a bad profile or
    // domain), the endpoints and the threads.
    explicit Worker(WorkerOptions options);
    ~Worker();
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;

    const std::string& id() const;
    std::size_t threads() const;

    // Serves until request_stop(), then shuts down cleanly: publishes state "stopping", drops
    // waiting and unstarted batches, finishes and publishes the started ones (drain_timeout),
    // disposes its WorkerStatus and waits for acknowledgements. Call once.
    void run();
    // Thread safe (not async-signal safe: call it from a signal-waiting thread).
    void request_stop();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace trajswarm::worker
