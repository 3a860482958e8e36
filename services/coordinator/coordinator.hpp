#pragma once
// The coordinator service: receives plan requests over DDS, validates them, runs one PlanSession
// per accepted request, splits every iteration into batches for the live workers (round robin
// over the running requests), tells the results in candidate-id order, publishes status,
// progress and the improved best (rate-limited), checkpoints with every progress report and
// resumes unfinished requests on start. One thread: DDS listener threads only queue samples
// (docs/protocol.md).
#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include "batch_scheduler.hpp"
#include "protocol/request_validation.hpp"
#include "trajswarm/dds/participant.hpp"

namespace trajswarm::coordinator {

struct CoordinatorConfig {
    std::string state_directory;  // checkpoints (created if missing)
    RequestLimits limits;
    SchedulerConfig scheduler = [] {
        SchedulerConfig c;
        c.batch_size = 0;              // automatic: about one batch per worker thread
        c.min_deadline_seconds = 1.0;  // a lost batch costs at most about this long
        return c;
    }();
    double worker_timeout_seconds = 2.0;  // no heartbeat for this long: the worker is gone
    // Batches a worker may hold, per thread: 2, so that it has the next one (e.g. of another
    // request, or of a large population's second round) while it evaluates.
    std::size_t batches_per_thread = 2;
    double status_interval_seconds = 0.5;  // RUNNING status refresh
    // While running, Progress is published at most this often (0: after every iteration; each
    // costs the coordinator and every subscriber a message); the last iteration's always is.
    double progress_interval_seconds = 0.05;
    // While running, an improved BestTrajectory is published at most this often (0: every one);
    // the next Progress carries the improved cost, and the final best is always published.
    double best_interval_seconds = 0.25;
    // A request waiting for workers longer than this fails; 0: it waits for ever.
    double no_worker_timeout_seconds = 0.0;
    // A running request whose client is gone (the PlanRequest writer of the participant that
    // submitted it unmatched: it exited, or died and its lease expired) is cancelled after this
    // long, unless that participant's writer matches again; 0: requests outlive their clients.
    double client_grace_seconds = 30.0;
    // Status, best and progress instances of finished requests are disposed after this long.
    double retention_seconds = 600.0;
    // Finished requests' checkpoint records (kept so that a re-delivered request is answered,
    // not run again) are removed once older than this; 0: kept for ever.
    double keep_finished_seconds = 86400.0;
    // ...and the oldest first whenever more finished requests than this are kept: every keyed
    // writer holds at most 1024 instances (docs/protocol.md, "Instance hygiene").
    std::size_t max_retained_requests = 256;
    // Quotas: active (accepted, unfinished) requests in all and per submitting DDS participant.
    std::size_t max_active_requests = 64;
    std::size_t max_active_per_participant = 8;
};

class Coordinator {
  public:
    // Creates every reader and writer on `participant` and opens the state directory (throws
    // Error or dds::DdsError if that fails).
    Coordinator(const CoordinatorConfig& config, dds::ParticipantHandle participant);
    ~Coordinator();
    Coordinator(const Coordinator&) = delete;
    Coordinator& operator=(const Coordinator&) = delete;

    // Resumes the checkpointed requests, then serves until `stop` is set. Unfinished requests
    // keep their checkpoints, so the next start continues them.
    void run(const std::atomic<bool>& stop);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace trajswarm::coordinator
