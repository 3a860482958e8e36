#pragma once
// What the coordinator tells the clients about their requests: PlanStatus (with the summary and
// the verdict on the exported rows once finished), Progress and the improved BestTrajectory,
// rate-limited while running, and the retirement of a finished request's instances. Owns the
// three writers; knows nothing of workers or of the request lifecycle.
#include <optional>
#include <string>

#include "request_record.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/writer.hpp"

namespace trajswarm::coordinator {

struct PublicationIntervals {
    double status_seconds = 0.5;     // RUNNING status refresh
    double progress_seconds = 0.05;  // Progress at most this often while running
    double best_seconds = 0.25;      // an improved BestTrajectory at most this often
};

class RequestPublisher {
  public:
    RequestPublisher(const dds::ParticipantHandle& participant, PublicationIntervals intervals,
                     const CoordinatorClock& clock);

    // Sets r's state and publishes its status; with `with_summary` (terminal states) the summary
    // and, computed once, the verdict on the exported rows of its best.
    void publish_status(RequestRecord& r, idl_state state, const std::string& reason,
                        bool with_summary = false);
    // Republishes r's status if the last one is older than the status interval.
    void refresh_status(RequestRecord& r);
    // Writes a status that belongs to no record (rejections of unusable requests).
    void write_status(const trajswarm_idl::PlanStatus& s);
    // The improved best, exported densely (`final_export`) or at the optimisation's samples.
    void publish_best(RequestRecord& r, bool final_export);
    void publish_progress(RequestRecord& r, std::size_t active_workers);
    // Progress and best if their rate limits allow.
    void publish_due(RequestRecord& r, std::size_t active_workers);
    // r's status, best and progress instances unregistered: a finished request that is retired.
    void retire(RequestRecord& r);
    // True once every reader acknowledged r's last status and best: retiring r then loses no
    // final answer of a reader that lags.
    bool delivered(const RequestRecord& r);

    // The status of r in `state`: its session's iteration and evaluations if it has one, and the
    // summary with `summary_wall_seconds` as the wall time when that is given.
    static trajswarm_idl::PlanStatus status_message(const RequestRecord& r, idl_state state,
                                                    const std::string& reason,
                                                    std::optional<double> summary_wall_seconds);
    // r.best_breakdown for the optimiser's best: the session's, or evaluated here if that does
    // not match (logged: a worker whose cost differs from the coordinator's).
    static void refresh_best_breakdown(RequestRecord& r);

  private:
    static void check_final_trajectory(RequestRecord& r);
    static void keep_verdict(RequestRecord& r, TrajectoryVerdictSummary v);

    PublicationIntervals intervals_;
    const CoordinatorClock& clock_;
    dds::Writer<trajswarm_idl::PlanStatus> status_writer_;
    dds::Writer<trajswarm_idl::Progress> progress_writer_;
    dds::Writer<trajswarm_idl::BestTrajectory> best_writer_;
};

}  // namespace trajswarm::coordinator
