#include "request_publisher.hpp"

#include <cmath>
#include <exception>
#include <utility>

#include <spdlog/spdlog.h>

#include "trajswarm/core/error.hpp"
#include "trajswarm/dds/wire_bounds.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

namespace trajswarm::coordinator {
namespace {

// Improvements published before the final one use the optimisation's own samples (density 1):
// about 1.5 ms instead of 25 ms for the dense export the result files use.
ExportOptions interim_export_options() {
    ExportOptions options;
    options.density_factor = 1;
    return options;
}

TrajectoryVerdictSummary verdict_of(const ExportedTrajectory& t) {
    TrajectoryVerdictSummary v;
    v.feasible = t.verdict.feasible;
    v.reason = t.verdict.reasons.empty() ? std::string() : t.verdict.reasons.front();
    v.duration = t.duration;
    return v;
}

// The optimiser ranks a NaN cost as +inf.
bool same_cost(double total, double ranked) {
    return total == ranked || (std::isnan(total) && std::isinf(ranked));
}

}  // namespace

RequestPublisher::RequestPublisher(const dds::ParticipantHandle& participant,
                                   PublicationIntervals intervals, const CoordinatorClock& clock)
    : intervals_(intervals),
      clock_(clock),
      status_writer_(participant),
      progress_writer_(participant),
      best_writer_(participant) {}

trajswarm_idl::PlanStatus RequestPublisher::status_message(
    const RequestRecord& r, idl_state state, const std::string& reason,
    std::optional<double> summary_wall_seconds) {
    trajswarm_idl::PlanStatus s;
    s.request_id(r.data.request_id);
    s.state(state);
    s.reason(dds::truncated(reason, trajswarm_idl::REASON_MAX));
    s.client_id(r.data.client_id);
    if (!r.session) {
        return s;
    }
    s.iteration(r.session->iteration());
    s.evaluations(r.session->evaluations());
    if (summary_wall_seconds) {
        s.has_summary(true);
        s.summary(
            summary_of(*r.session, *summary_wall_seconds, r.evaluation_seconds, r.max_threads));
        if (r.trajectory_verdict) {
            s.summary().trajectory_checked(true);
            s.summary().trajectory_feasible(r.trajectory_verdict->feasible);
            s.summary().infeasible_reason(
                dds::truncated(r.trajectory_verdict->reason, trajswarm_idl::REASON_MAX));
            s.summary().exported_duration(r.trajectory_verdict->duration);
        }
    }
    return s;
}

void RequestPublisher::keep_verdict(RequestRecord& r, TrajectoryVerdictSummary v) {
    spdlog::info("request '{}': exported best {} ({:.4f} s){}{}", r.data.request_id,
                 v.feasible ? "feasible" : "NOT feasible", v.duration, v.reason.empty() ? "" : ": ",
                 v.reason);
    r.trajectory_verdict = std::move(v);
}

// The verdict on the final best's dense export, once per request: the summary's feasible is the
// same verdict `trajswarm plan` writes to result.json. The final publish_best() exports it
// already and keeps its verdict; exported here only if that did not happen (about 25 ms).
void RequestPublisher::check_final_trajectory(RequestRecord& r) {
    if (r.trajectory_verdict || !r.model || !r.session)
        return;
    const std::vector<double>& x = r.session->optimizer().best().x;
    if (x.empty())
        return;
    TrajectoryVerdictSummary v;
    try {
        v = verdict_of(export_trajectory(*r.model, x));
    } catch (const Error& e) {
        v.reason = std::string("the best could not be exported: ") + e.what();
    }
    keep_verdict(r, std::move(v));
}

void RequestPublisher::publish_status(RequestRecord& r, idl_state state, const std::string& reason,
                                      bool with_summary) {
    if (with_summary)
        check_final_trajectory(r);
    r.state = state;
    r.reason = reason;
    const double now = clock_.now();
    const trajswarm_idl::PlanStatus s =
        status_message(r, state, reason,
                       with_summary && r.session
                           ? std::optional<double>(r.stopped_elapsed.value_or(r.elapsed(now)))
                           : std::nullopt);
    r.last_status = s;
    r.last_status_time = now;
    write_status(s);
}

void RequestPublisher::refresh_status(RequestRecord& r) {
    if (clock_.now() - r.last_status_time >= intervals_.status_seconds) {
        publish_status(r, r.state, r.reason);
    }
}

void RequestPublisher::write_status(const trajswarm_idl::PlanStatus& s) {
    try {
        status_writer_.write(s);
    } catch (const std::exception& e) {
        spdlog::error("request '{}': status not published: {}", s.request_id(), e.what());
    }
}

void RequestPublisher::publish_best(RequestRecord& r, bool final_export) {
    const Optimizer& optimizer = r.session->optimizer();
    const BestPoint& best = optimizer.best();
    if (best.x.empty()) {
        return;
    }
    trajswarm_idl::BestTrajectory message;
    try {
        const ExportedTrajectory trajectory = export_trajectory(
            *r.model, best.x, final_export ? ExportOptions{} : interim_export_options());
        if (final_export && !r.trajectory_verdict) {
            keep_verdict(r, verdict_of(trajectory));  // check_final_trajectory()'s export
        }
        message = best_trajectory_message(r.data.request_id, optimizer.iteration(),
                                          optimizer.evaluations(), best.cost, r.best_breakdown,
                                          best.x, trajectory);
    } catch (const std::exception& e) {
        spdlog::warn(
            "request '{}': trajectory export of the best failed ({}); publishing the decision "
            "vector only",
            r.data.request_id, e.what());
        message.request_id(r.data.request_id);
        message.iteration(optimizer.iteration());
        message.evaluations(optimizer.evaluations());
        message.cost(best.cost);
        message.breakdown(to_wire(r.best_breakdown));
        message.decision(best.x);
    }
    try {
        best_writer_.write(message);
        r.best_publication.published(clock_.now());
    } catch (const std::exception& e) {
        spdlog::error("request '{}': best trajectory not published: {}", r.data.request_id,
                      e.what());
    }
}

// The best's breakdown as the workers computed it (the session keeps it with the optimiser's
// ranking). Evaluated here only if the session's does not match the optimiser's best, which
// should not happen: then a worker whose cost differs from the coordinator's is logged.
void RequestPublisher::refresh_best_breakdown(RequestRecord& r) {
    const BestPoint& best = r.session->optimizer().best();
    if (best.x.empty()) {
        return;
    }
    if (r.session->has_best() && same_cost(r.session->best_breakdown().total, best.cost)) {
        r.best_breakdown = r.session->best_breakdown();
        return;
    }
    CostWorkspace workspace(*r.model);
    r.best_breakdown = evaluate(*r.model, best.x.data(), workspace);
    if (!same_cost(r.best_breakdown.total, best.cost)) {
        spdlog::warn(
            "request '{}': the best candidate's cost from the workers ({:.17g}) differs from the "
            "coordinator's ({:.17g})",
            r.data.request_id, best.cost, r.best_breakdown.total);
    }
}

void RequestPublisher::publish_progress(RequestRecord& r, std::size_t active_workers) {
    const PlanSession& session = *r.session;
    const double now = clock_.now();
    trajswarm_idl::Progress p;
    p.request_id(r.data.request_id);
    p.iteration(session.iteration());
    p.evaluations(session.evaluations());
    p.best_cost(session.optimizer().best().cost);
    p.best_breakdown(to_wire(r.best_breakdown));
    const double running = now - r.started;
    p.evaluations_per_second(
        running > 0 ? static_cast<double>(session.evaluations() - r.evaluations_at_start) / running
                    : 0.0);
    p.active_workers(static_cast<std::uint32_t>(active_workers));
    r.progress_publication.published(now);
    try {
        progress_writer_.write(p);
    } catch (const std::exception& e) {
        spdlog::warn("request '{}': progress not published: {}", r.data.request_id, e.what());
    }
}

// Progress after at most the progress interval, whether or not iterations follow (the loop's tick
// catches a request that stopped iterating: waiting for workers, say). The timed export of an
// improved best costs about as much as a few evaluations: at most one every best interval while
// running (the next Progress carries the improved cost and breakdown); the final best is always
// published when the request finishes.
void RequestPublisher::publish_due(RequestRecord& r, std::size_t active_workers) {
    const double now = clock_.now();
    if (r.progress_publication.due(now, intervals_.progress_seconds)) {
        publish_progress(r, active_workers);
    }
    if (r.best_publication.due(now, intervals_.best_seconds)) {
        publish_best(r, false);
    }
}

void RequestPublisher::retire(RequestRecord& r) {
    r.disposed = true;
    try {
        status_writer_.retire(r.last_status);
        trajswarm_idl::BestTrajectory best;
        best.request_id(r.data.request_id);
        best_writer_.retire(best);
        trajswarm_idl::Progress progress;
        progress.request_id(r.data.request_id);
        progress_writer_.retire(progress);
    } catch (const std::exception& e) {
        spdlog::debug("request '{}': instances not disposed: {}", r.data.request_id, e.what());
    }
}

bool RequestPublisher::delivered(const RequestRecord& r) {
    trajswarm_idl::BestTrajectory best;
    best.request_id(r.data.request_id);
    return status_writer_.acknowledged(r.last_status) && best_writer_.acknowledged(best);
}

}  // namespace trajswarm::coordinator
