#pragma once
// What the coordinator knows of one request, from its first delivery to its retirement: the
// request itself and who sent it, the run while it is active, and what was last published.
// Plain data: the coordinator's parts (lifecycle, publishing, dispatching, resume) act on it.
#include <chrono>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "batch_scheduler.hpp"
#include "checkpoint.hpp"
#include "protocol/plan_request.hpp"
#include "protocol/wire.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/planning/plan_session.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::coordinator {

using idl_state = trajswarm_idl::PlanState;

// Seconds since the coordinator started: the one clock of its decisions.
class CoordinatorClock {
  public:
    double now() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_).count();
    }

  private:
    std::chrono::steady_clock::time_point epoch_ = std::chrono::steady_clock::now();
};

// Something to publish at most once per interval: `pending` since it changed, `last` when it was
// last published.
struct RateLimited {
    bool pending = false;
    double last = -std::numeric_limits<double>::infinity();

    bool due(double now, double interval) const { return pending && now - last >= interval; }
    void published(double now) {
        pending = false;
        last = now;
    }
};

// The verdict on the exported rows of the final best, computed once when the request finishes.
struct TrajectoryVerdictSummary {
    bool feasible = false;
    std::string reason;
    double duration = 0.0;
};

struct RequestRecord {
    // The request and its submitter.
    PlanRequestData data;
    std::uint64_t fingerprint = 0;
    // The participant that submitted it (zero for one resumed from a checkpoint until its client
    // re-delivers it): only it may cancel it or reuse its id.
    dds::ParticipantId submitter{};
    idl_state state = trajswarm_idl::RECEIVED;
    std::string reason;

    // The run, while active (accepted, not finished).
    std::unique_ptr<CostModel> model;
    std::unique_ptr<PlanSession> session;
    std::unique_ptr<CostWorkspace> claim_workspace;  // verify_best_claims', for `model`
    // The iteration's batches and who answered them; the answers themselves wait in the session.
    std::unique_ptr<BatchScheduler> scheduler;
    std::uint64_t revision = 1;
    double started = 0.0;         // coordinator clock when this run (re)started it
    double elapsed_offset = 0.0;  // wall time of earlier runs (from the checkpoint)
    double waiting_since = 0.0;
    double evaluation_seconds = 0.0;
    // Wall time of the run when the optimisation stopped (set by finish(), before the final
    // best is exported and checked): the summary's wall_seconds, like the in-process runner's.
    std::optional<double> stopped_elapsed;
    std::uint32_t max_threads = 0;
    std::uint64_t evaluations_at_start = 0;
    std::map<std::string, std::uint64_t> answered_by;  // batches accepted per worker
    // The last checkpoint written, kept so that the next one reuses its request copy (the
    // scenario and URDF, tens of kilobytes, never change) and its snapshot buffer.
    Checkpoint checkpoint;

    // What was published.
    trajswarm_idl::PlanStatus last_status;  // republished for re-deliveries and duplicates
    double last_status_time = -std::numeric_limits<double>::infinity();
    RateLimited progress_publication;  // an iteration not yet reported
    RateLimited best_publication;      // an improved best not yet published
    bool has_known_best = false;       // known_best holds the best seen so far
    double known_best = std::numeric_limits<double>::infinity();
    CostBreakdown best_breakdown;  // of the best x, evaluated here (all fields)
    std::optional<TrajectoryVerdictSummary> trajectory_verdict;

    // Retirement of its instances once finished.
    double finished_at = 0.0;
    bool disposed = false;

    bool active() const { return session != nullptr && !is_terminal(state); }
    // Wall time of the run so far, at coordinator time `now`.
    double elapsed(double now) const { return elapsed_offset + (now - started); }
};

}  // namespace trajswarm::coordinator
