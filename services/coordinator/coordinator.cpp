#include "coordinator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "checkpoint.hpp"
#include "trajswarm/byte_stream.hpp"
#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/doorbell.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/wire_bounds.hpp"
#include "trajswarm/dds/writer.hpp"
#include "trajswarm/error.hpp"
#include "trajswarm/trajectory_export.hpp"
#include "wire.hpp"
#include "worker_registry.hpp"

namespace trajswarm::coordinator {
namespace {

using Clock = std::chrono::steady_clock;
using idl_state = trajswarm_idl::PlanState;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// How long the loop waits for an evaluation before looking at the other topics while a request
// is active (running or waiting for workers): dispatch also runs on this clock (batch
// deadlines, workers given room by a heartbeat). With none active it waits for a sample on any
// topic or for the next tick instead.
constexpr std::chrono::milliseconds kPollPeriod{2};
// Expiry, wall-time and status checks run at most this often (s).
constexpr double kTickSeconds = 0.05;
// How often an unresponsive worker gets a duplicate batch to prove it hears the coordinator.
constexpr double kProbeSeconds = 2.0;
// A new worker whose batch reader may not be matched yet gets batches after this long (s).
constexpr double kJoinGraceSeconds = 1.0;
// A worker's claimed evaluation time is clamped to this (s): an absurd value must not push the
// deadlines to infinity.
constexpr double kMaxBatchSeconds = 3600.0;
// Cancels kept for requests not seen yet: a bound, so that a flood of them cannot grow memory.
constexpr std::size_t kMaxEarlyCancels = 1024;
// Improvements published between the final one use the optimisation's own samples (density 1):
// about 1.5 ms instead of 25 ms for the dense export the result files use.
ExportOptions interim_export_options() {
    ExportOptions options;
    options.density_factor = 1;
    return options;
}

// Something to publish at most once per interval: `pending` since it changed, `last` when it was
// last published.
struct RateLimited {
    bool pending = false;
    double last = -kInfinity;

    bool due(double now, double interval) const { return pending && now - last >= interval; }
    void published(double now) {
        pending = false;
        last = now;
    }
};

}  // namespace

struct Coordinator::Impl {
    struct Request {
        PlanRequestData data;
        std::uint64_t fingerprint = 0;
        idl_state state = trajswarm_idl::RECEIVED;
        std::string reason;
        trajswarm_idl::PlanStatus last_status;  // republished for re-deliveries and duplicates

        // While active (accepted, not finished):
        std::unique_ptr<CostModel> model;
        std::unique_ptr<PlanSession> session;
        std::unique_ptr<BatchScheduler> scheduler;
        std::map<std::uint64_t, CostBreakdown> results;  // current iteration, by candidate id
        std::uint64_t revision = 1;
        double started = 0.0;         // coordinator clock when this run (re)started it
        double elapsed_offset = 0.0;  // wall time of earlier runs (from the checkpoint)
        double waiting_since = 0.0;
        double evaluation_seconds = 0.0;
        std::uint32_t max_threads = 0;
        std::uint64_t evaluations_at_start = 0;
        // The verdict on the exported rows of the final best, computed once when it finishes.
        struct TrajectoryVerdictSummary {
            bool feasible = false;
            std::string reason;
            double duration = 0.0;
        };
        std::optional<TrajectoryVerdictSummary> trajectory_verdict;
        bool has_known_best = false;  // known_best holds the best seen so far
        double known_best = kInfinity;
        // The last checkpoint written, kept so that the next one reuses its request copy (the
        // scenario and URDF, tens of kilobytes, never change) and its snapshot buffer.
        Checkpoint checkpoint;
        RateLimited progress_publication;  // an iteration not yet reported
        RateLimited best_publication;      // an improved best not yet published
        CostBreakdown best_breakdown;      // of the best x, evaluated here (all fields)
        double last_status_time = -kInfinity;

        std::map<std::string, std::uint64_t> answered_by;  // batches accepted per worker
        // The participant that submitted it (zero for one resumed from a checkpoint until its
        // client re-delivers it): only it may cancel it or reuse its id.
        dds::ParticipantId submitter{};

        double finished_at = 0.0;
        bool disposed = false;

        bool active() const { return session != nullptr && !is_terminal(state); }
    };

    Impl(const CoordinatorConfig& c, dds::ParticipantHandle p)
        : config(c),
          participant(std::move(p)),
          store(c.state_directory),
          workers(c.worker_timeout_seconds, c.batches_per_thread),
          status_writer(participant),
          problem_writer(participant),
          progress_writer(participant),
          best_writer(participant),
          request_reader(participant, [this] { doorbell.ring(); }),
          cancel_reader(participant, [this] { doorbell.ring(); }),
          evaluation_reader(participant, [this] { doorbell.ring(); }),
          worker_reader(participant, [this] { doorbell.ring(); }),
          epoch(Clock::now()) {}

    double now() const { return std::chrono::duration<double>(Clock::now() - epoch).count(); }
    double elapsed(const Request& r) const { return r.elapsed_offset + (now() - r.started); }

    // --- publishing -------------------------------------------------------------------------

    // The status of `r` in `state`: its session's iteration and evaluations if it has one, and
    // the summary with `summary_wall_seconds` as the wall time when that is given.
    static trajswarm_idl::PlanStatus status_message(const Request& r, idl_state state,
                                                    const std::string& reason,
                                                    std::optional<double> summary_wall_seconds) {
        trajswarm_idl::PlanStatus s;
        s.request_id(r.data.request_id);
        s.state(state);
        s.reason(dds::truncated(reason, trajswarm_idl::REASON_MAX));
        s.client_id(r.data.client_id);
        if (r.session) {
            s.iteration(r.session->iteration());
            s.evaluations(r.session->evaluations());
            if (summary_wall_seconds) {
                s.has_summary(true);
                s.summary(summary_of(*r.session, *summary_wall_seconds, r.evaluation_seconds,
                                     r.max_threads));
                if (r.trajectory_verdict) {
                    s.summary().trajectory_checked(true);
                    s.summary().trajectory_feasible(r.trajectory_verdict->feasible);
                    s.summary().infeasible_reason(
                        dds::truncated(r.trajectory_verdict->reason, trajswarm_idl::REASON_MAX));
                    s.summary().exported_duration(r.trajectory_verdict->duration);
                }
            }
        }
        return s;
    }

    // Exports the final best and checks its rows, once per request (about 0.1-0.5 s): the
    // summary's feasible is the same verdict `trajswarm plan` writes to result.json.
    static void check_final_trajectory(Request& r) {
        if (r.trajectory_verdict || !r.model || !r.session)
            return;
        const std::vector<double>& x = r.session->optimizer().best().x;
        if (x.empty())
            return;
        Request::TrajectoryVerdictSummary v;
        try {
            const ExportedTrajectory t = export_trajectory(*r.model, x);
            v.feasible = t.verdict.feasible;
            v.reason = t.verdict.reasons.empty() ? std::string() : t.verdict.reasons.front();
            v.duration = t.duration;
        } catch (const Error& e) {
            v.reason = std::string("the best could not be exported: ") + e.what();
        }
        spdlog::info("request '{}': exported best {} ({:.4f} s){}{}", r.data.request_id,
                     v.feasible ? "feasible" : "NOT feasible", v.duration,
                     v.reason.empty() ? "" : ": ", v.reason);
        r.trajectory_verdict = std::move(v);
    }

    void publish_status(Request& r, idl_state state, const std::string& reason,
                        bool with_summary = false) {
        if (with_summary)
            check_final_trajectory(r);
        r.state = state;
        r.reason = reason;
        const trajswarm_idl::PlanStatus s = status_message(
            r, state, reason,
            with_summary && r.session ? std::optional<double>(elapsed(r)) : std::nullopt);
        r.last_status = s;
        r.last_status_time = now();
        write_status(s);
    }

    void write_status(const trajswarm_idl::PlanStatus& s) {
        try {
            status_writer.write(s);
        } catch (const std::exception& e) {
            spdlog::error("request '{}': status not published: {}", s.request_id(), e.what());
        }
    }

    trajswarm_idl::Problem problem_of(const Request& r) const {
        trajswarm_idl::Problem p;
        p.request_id(r.data.request_id);
        p.revision(r.revision);
        p.scenario_yaml(r.data.scenario_yaml);
        p.robot_urdf(r.data.robot_urdf);
        p.acceleration_limits(r.data.acceleration_limits);
        p.dimension(static_cast<std::uint32_t>(r.model->dimension()));
        return p;
    }

    void publish_best(Request& r, bool final_export) {
        const Optimizer& optimizer = r.session->optimizer();
        const BestPoint& best = optimizer.best();
        if (best.x.empty()) {
            return;
        }
        trajswarm_idl::BestTrajectory message;
        try {
            const ExportedTrajectory trajectory = export_trajectory(
                *r.model, best.x, final_export ? ExportOptions{} : interim_export_options());
            message = best_trajectory_message(r.data.request_id, optimizer.iteration(),
                                              optimizer.evaluations(), best.cost, r.best_breakdown,
                                              best.x, trajectory);
        } catch (const std::exception& e) {
            spdlog::warn(
                "request '{}': trajectory export of the best failed ({}); publishing "
                "the decision vector only",
                r.data.request_id, e.what());
            message.request_id(r.data.request_id);
            message.iteration(optimizer.iteration());
            message.evaluations(optimizer.evaluations());
            message.cost(best.cost);
            message.breakdown(to_wire(r.best_breakdown));
            message.decision(best.x);
        }
        try {
            best_writer.write(message);
            r.best_publication.published(now());
        } catch (const std::exception& e) {
            spdlog::error("request '{}': best trajectory not published: {}", r.data.request_id,
                          e.what());
        }
    }

    // The optimiser ranks a NaN cost as +inf.
    static bool same_cost(double total, double ranked) {
        return total == ranked || (std::isnan(total) && std::isinf(ranked));
    }

    // The best's breakdown as the workers computed it (the session keeps it with the optimiser's
    // ranking). Evaluated here only if the session's does not match the optimiser's best, which
    // should not happen: then a worker whose cost differs from the coordinator's is logged.
    void refresh_best_breakdown(Request& r) {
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
                "request '{}': the best candidate's cost from the workers ({:.17g}) differs "
                "from the coordinator's ({:.17g})",
                r.data.request_id, best.cost, r.best_breakdown.total);
        }
    }

    void publish_progress(Request& r) {
        const PlanSession& session = *r.session;
        trajswarm_idl::Progress p;
        p.request_id(r.data.request_id);
        p.iteration(session.iteration());
        p.evaluations(session.evaluations());
        p.best_cost(session.optimizer().best().cost);
        p.best_breakdown(to_wire(r.best_breakdown));
        const double running = now() - r.started;
        p.evaluations_per_second(
            running > 0
                ? static_cast<double>(session.evaluations() - r.evaluations_at_start) / running
                : 0.0);
        p.active_workers(static_cast<std::uint32_t>(workers.size()));
        r.progress_publication.published(now());
        try {
            progress_writer.write(p);
        } catch (const std::exception& e) {
            spdlog::warn("request '{}': progress not published: {}", r.data.request_id, e.what());
        }
    }

    void save_checkpoint(Request& r) {
        Checkpoint& c = r.checkpoint;
        if (c.request.request_id != r.data.request_id) {
            c.request = r.data;
        }
        c.problem_revision = r.revision;
        c.next_batch_id = r.scheduler ? r.scheduler->next_batch_id() : 0;
        c.evaluation_seconds = r.evaluation_seconds;
        c.max_worker_threads = r.max_threads;
        ByteWriter snapshot(std::move(c.session));  // reused: written every iteration
        r.session->write_snapshot(snapshot);
        c.session = snapshot.release();
        c.finished = is_terminal(r.state);
        c.final_state = static_cast<std::uint32_t>(r.state);
        c.final_reason = r.reason;
        try {
            store.save(c);
        } catch (const std::exception& e) {
            spdlog::error("request '{}': checkpoint not written: {}", r.data.request_id, e.what());
        }
    }

    // --- lifecycle --------------------------------------------------------------------------

    // Active requests submitted by `who`.
    std::size_t active_of(const dds::ParticipantId& who) const {
        std::size_t count = 0;
        for (const std::string& id : running) {
            const auto it = requests.find(id);
            count += it != requests.end() && it->second.submitter == who;
        }
        return count;
    }

    void on_request(const trajswarm_idl::PlanRequest& wire, const dds::ParticipantId& from) {
        PlanRequestData data = from_wire(wire);
        const std::string id = data.request_id;  // a copy: data is moved below
        if (id.empty()) {
            trajswarm_idl::PlanStatus s;
            s.state(trajswarm_idl::REJECTED);
            s.reason("empty request id");
            s.client_id(data.client_id);
            spdlog::warn("rejected a request of client '{}': empty request id", data.client_id);
            write_status(s);
            return;
        }
        if (id.size() > dds::kMaxKeyLength) {
            spdlog::warn("ignored a request with a {}-character id: no status can be keyed by it",
                         id.size());
            return;
        }
        const std::uint64_t fingerprint = request_fingerprint(data);
        const auto known = requests.find(id);
        if (known != requests.end()) {
            Request& original = known->second;
            if (original.fingerprint == fingerprint) {
                if (original.submitter == dds::ParticipantId{}) {
                    original.submitter = from;  // resumed from a checkpoint: bound at re-delivery
                }
                // The same request again (durable re-delivery): keep answering with its status.
                if (is_terminal(original.state)) {
                    write_status(original.last_status);
                }
                return;
            }
            if (original.submitter != from && data.client_id == original.data.client_id) {
                // Another participant under the original's client id: a rejection written with
                // that client id would end the original's client. Not answered at all. (Another
                // client's duplicate, with its own client id, is rejected as before.)
                note_ignored("a request reusing another participant's request id",
                             "'" + id + "' from " + dds::to_string(from));
                return;
            }
            reject_duplicate(data, original);
            return;
        }

        Request& r = requests[id];
        r.data = std::move(data);
        r.fingerprint = fingerprint;
        r.submitter = from;
        publish_status(r, trajswarm_idl::RECEIVED, "");
        ValidatedRequest validated;
        try {
            if (running.size() >= config.max_active_requests) {
                throw Error("quota: the coordinator runs " + std::to_string(running.size()) +
                            " requests, at most " + std::to_string(config.max_active_requests) +
                            "; submit again later");
            }
            if (active_of(from) >= config.max_active_per_participant) {
                throw Error("quota: this client already has " +
                            std::to_string(config.max_active_per_participant) +
                            " active requests; wait for one to end");
            }
            validated = validate_request(r.data, config.limits);
        } catch (const std::exception& e) {
            spdlog::warn("request '{}' of client '{}' rejected: {}", id, r.data.client_id,
                         e.what());
            publish_status(r, trajswarm_idl::REJECTED, e.what());
            r.finished_at = now();
            release_texts(r);
            finished_order.push_back(id);
            return;
        }
        r.model = std::move(validated.model);
        r.session = std::move(validated.session);
        r.scheduler = std::make_unique<BatchScheduler>(config.scheduler);
        r.revision = 1;
        r.started = now();
        r.waiting_since = r.started;
        spdlog::info(
            "request '{}' of client '{}' accepted: {} seed {}, {} evaluations at most, "
            "dimension {}",
            id, r.data.client_id, r.data.algorithm, r.data.seed,
            r.session->spec().budget.max_evaluations, r.model->dimension());
        publish_status(r, trajswarm_idl::ACCEPTED, "");
        start_run(r, 0);
        const auto early = cancelled_early.find(id);
        if (early != cancelled_early.end()) {
            cancelled_early.erase(early);
            cancel(r, "cancelled before it started");
        }
    }

    // The scenario texts of a request that will not run (again): up to megabytes each. The
    // fingerprint stays, so a re-delivery is still recognised.
    static void release_texts(Request& r) {
        std::string().swap(r.data.scenario_yaml);
        std::string().swap(r.data.robot_urdf);
    }

    void reject_duplicate(const PlanRequestData& data, const Request& original) {
        const std::string reason = std::string(kDuplicateReasonPrefix) + " '" + data.request_id +
                                   "': already " + state_name(original.state) + " for client '" +
                                   original.data.client_id + "'";
        spdlog::warn("request of client '{}' rejected: {}", data.client_id, reason);
        trajswarm_idl::PlanStatus s;
        s.request_id(data.request_id);
        s.state(trajswarm_idl::REJECTED);
        s.reason(dds::truncated(reason, trajswarm_idl::REASON_MAX));
        s.client_id(data.client_id);
        write_status(s);
        // The instance is shared: put the original's state back for everyone else.
        write_status(original.last_status);
    }

    // Publishes the Problem, checkpoints and hands out the first (or resumed) iteration.
    void start_run(Request& r, std::uint64_t first_batch_id) {
        try {
            problem_writer.write(problem_of(r));
        } catch (const std::exception& e) {
            fail(r, std::string("cannot publish the problem: ") + e.what());
            return;
        }
        r.evaluations_at_start = r.session->evaluations();
        running.push_back(r.data.request_id);
        if (r.session->stopped()) {  // checkpointed just before finishing
            finish(r);
            return;
        }
        save_checkpoint(r);
        start_iteration(r, first_batch_id);
        update_waiting(r);
    }

    void update_waiting(Request& r) {
        if (workers.size() == 0 && r.state != trajswarm_idl::WAITING_FOR_WORKERS) {
            r.waiting_since = now();
            publish_status(r, trajswarm_idl::WAITING_FOR_WORKERS, "no live worker");
            spdlog::info("request '{}' waits for workers", r.data.request_id);
        } else if (workers.size() > 0 && r.state != trajswarm_idl::RUNNING) {
            publish_status(r, trajswarm_idl::RUNNING, "");
        }
    }

    void on_cancel(const trajswarm_idl::CancelRequest& c, const dds::ParticipantId& from) {
        const auto it = requests.find(c.request_id());
        if (it == requests.end()) {
            if (cancelled_early.size() < kMaxEarlyCancels) {
                cancelled_early.emplace(c.request_id(), from);  // its request may be on its way
            }
            return;
        }
        // Any participant may still cancel: `trajswarm cancel ID` is another participant than the
        // plan client. Restricting it needs a cancel capability or DDS Security permissions.
        if (it->second.submitter != from) {
            spdlog::info("request '{}': cancel from {}, not the submitting participant",
                         c.request_id(), dds::to_string(from));
        }
        if (it->second.active()) {
            cancel(it->second, "cancelled by client '" + c.client_id() + "'");
        }
    }

    void cancel(Request& r, const std::string& why) {
        spdlog::info("request '{}' {} at iteration {}", r.data.request_id, why,
                     r.session->iteration());
        r.session->cancel();
        finish(r, why);
    }

    void fail(Request& r, const std::string& why) {
        spdlog::error("request '{}' failed: {}", r.data.request_id, why);
        if (r.session && !r.session->stopped()) {
            r.session->cancel();
        }
        finish(r, why, trajswarm_idl::FAILED);
    }

    // Final best, terminal status with summary, Problem disposed, done record written.
    void finish(Request& r, const std::string& note = "",
                idl_state forced = trajswarm_idl::SUCCEEDED) {
        const StopReason reason = r.session->stop_reason();
        idl_state state = forced;
        if (forced == trajswarm_idl::SUCCEEDED && reason == StopReason::cancelled) {
            state = trajswarm_idl::CANCELLED;
        }
        if (r.progress_publication.pending) {
            publish_progress(r);  // the last iteration's, if the rate limit held it back
        }
        publish_best(r, true);
        const std::string why = note.empty() ? to_string(reason) : note;
        publish_status(r, state, why, true);
        spdlog::info("request '{}' {}: {} after {} evaluations, best cost {:.6g}",
                     r.data.request_id, state_name(state), to_string(reason),
                     r.session->evaluations(), r.session->optimizer().best().cost);
        if (!r.answered_by.empty()) {
            std::string who;
            for (const auto& [worker, batches] : r.answered_by) {
                who += (who.empty() ? "" : " ") + worker + "=" + std::to_string(batches);
            }
            spdlog::info("request '{}' answered by {}", r.data.request_id, who);
        }
        try {
            problem_writer.dispose(problem_of(r));
        } catch (const std::exception& e) {
            spdlog::warn("request '{}': problem not disposed: {}", r.data.request_id, e.what());
        }
        save_checkpoint(r);
        finished_records.emplace_back(now(), r.data.request_id);
        running.erase(std::remove(running.begin(), running.end(), r.data.request_id),
                      running.end());
        r.finished_at = now();
        r.scheduler.reset();
        r.results.clear();
        r.model.reset();
        r.session.reset();
        r.checkpoint = Checkpoint();  // its buffers: the record on disk is final
        release_texts(r);
        finished_order.push_back(r.data.request_id);
    }

    // --- work -------------------------------------------------------------------------------

    void on_evaluation(const trajswarm_idl::EvaluationBatch& e, const dds::ParticipantId& from) {
        const auto it = requests.find(e.request_id());
        if (it == requests.end() || !it->second.active()) {
            return;
        }
        // Only the participant bound to the worker id may answer under it.
        const auto owner = worker_owner.find(e.worker_id());
        if (owner == worker_owner.end() || owner->second != from) {
            note_ignored("an answer from a participant that is not the worker it names",
                         "request '" + e.request_id() + "' batch " + std::to_string(e.batch_id()) +
                             " under '" + e.worker_id() + "' from " + dds::to_string(from));
            return;
        }
        Request& r = it->second;
        if (e.problem_revision() != r.revision) {
            return;  // computed for an earlier run of this request
        }
        std::vector<CostBreakdown> results;
        std::string problem;
        if (!evaluation_results(e, results, problem)) {
            spdlog::warn("request '{}': ignored batch {} from worker '{}': {}", r.data.request_id,
                         e.batch_id(), e.worker_id(), problem);
            return;
        }
        std::vector<double> totals(results.size());
        for (std::size_t i = 0; i < results.size(); ++i) {
            totals[i] = results[i].total;
        }
        if (workers.mark_responsive(e.worker_id())) {
            spdlog::info("worker '{}' answered again: back in service", e.worker_id());
        }
        double seconds = e.evaluation_seconds();
        seconds = std::isfinite(seconds) ? std::clamp(seconds, 0.0, kMaxBatchSeconds) : 0.0;
        if (!r.scheduler->record(e.batch_id(), e.candidate_ids(), totals, seconds, e.worker_id(),
                                 std::max<std::uint32_t>(1, workers.threads(e.worker_id())))) {
            return;  // duplicate, late (other iteration) or not matching the batch
        }
        for (std::size_t i = 0; i < results.size(); ++i) {
            r.results.emplace(e.candidate_ids()[i], results[i]);
        }
        r.evaluation_seconds += seconds;
        ++r.answered_by[e.worker_id()];
        if (r.scheduler->iteration_complete()) {
            complete_iteration(r);
        }
    }

    void complete_iteration(Request& r) {
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        r.scheduler->results(ids, costs);
        std::vector<CostBreakdown> results;
        results.reserve(ids.size());
        for (std::uint64_t id : ids) {
            results.push_back(r.results.at(id));
        }
        r.results.clear();
        verify_best_claims(r, ids, results);
        try {
            r.session->tell(ids, results, elapsed(r));
        } catch (const std::exception& e) {
            fail(r, std::string("internal error while telling results: ") + e.what());
            return;
        }
        r.max_threads = std::max(r.max_threads, workers.total_threads());
        const double best = r.session->optimizer().best().cost;
        const bool improved = !r.has_known_best || best < r.known_best;
        if (improved) {
            r.has_known_best = true;
            r.known_best = best;
            refresh_best_breakdown(r);
        }
        if (r.session->stopped()) {
            publish_progress(r);
            finish(r);
            return;
        }
        // Workers first: the next iteration's batches go out before the bookkeeping below.
        start_iteration(r, r.scheduler->next_batch_id());
        dispatch();
        r.progress_publication.pending = true;
        publish_progress_if_due(r);
        if (improved) {
            r.best_publication.pending = true;
        }
        publish_best_if_due(r);
        if (now() - r.last_status_time >= config.status_interval_seconds) {
            publish_status(r, r.state, r.reason);
        }
        save_checkpoint(r);
    }

    // A worker's cost is only a claim. Before a candidate may become the best, the coordinator
    // evaluates it itself: the cost is a pure function of (scenario, x), so an honest worker's
    // claim is bit-identical and nothing changes. A claim that does not hold is replaced by the
    // real cost (logged), and the next lowest claim is checked, until one holds or none beats the
    // best: a forged cost can never become the result. Usually one evaluation per improvement.
    void verify_best_claims(Request& r, const std::vector<std::uint64_t>& ids,
                            std::vector<CostBreakdown>& results) {
        const BestPoint& best = r.session->optimizer().best();
        const double to_beat = best.x.empty() ? kInfinity : best.cost;
        std::map<std::uint64_t, const std::vector<double>*> x_of;
        for (const Candidate& c : r.session->iteration_candidates()) {
            x_of[c.id] = &c.x;
        }
        std::vector<std::size_t> order(ids.size());
        for (std::size_t i = 0; i < order.size(); ++i) {
            order[i] = i;
        }
        // NaN claims rank as +inf, as the optimiser ranks them.
        const auto rank = [&](std::size_t i) {
            return std::isnan(results[i].total) ? kInfinity : results[i].total;
        };
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return rank(a) < rank(b); });
        // A claim below `floor` would become the best; a corrected candidate's real cost is a
        // candidate for the best itself.
        double floor = to_beat;
        std::optional<CostWorkspace> workspace;
        for (const std::size_t i : order) {
            if (!(rank(i) < floor)) {
                return;  // no claim left that would become the best
            }
            const auto x = x_of.find(ids[i]);
            if (x == x_of.end()) {
                return;
            }
            if (!workspace) {
                workspace.emplace(*r.model);
            }
            const CostBreakdown actual = evaluate(*r.model, x->second->data(), *workspace);
            if (results[i].total == actual.total ||
                (std::isnan(results[i].total) && std::isnan(actual.total))) {
                return;  // the claim holds: it may become the best
            }
            spdlog::warn(
                "request '{}': candidate {} was answered with cost {:.17g}, its cost is {:.17g}; "
                "using the coordinator's",
                r.data.request_id, ids[i], results[i].total, actual.total);
            results[i] = actual;
            if (!std::isnan(actual.total)) {
                floor = std::min(floor, actual.total);
            }
        }
    }

    // Progress after at most progress_interval_seconds, whether or not iterations follow (the
    // loop's tick catches a request that stopped iterating: waiting for workers, say).
    void publish_progress_if_due(Request& r) {
        if (r.progress_publication.due(now(), config.progress_interval_seconds)) {
            publish_progress(r);
        }
    }

    // The timed export of an improved best costs about as much as a few evaluations: at most one
    // every best_interval_seconds while running (the next Progress carries the improved cost and
    // breakdown); the final best is always published by finish().
    void publish_best_if_due(Request& r) {
        if (r.best_publication.due(now(), config.best_interval_seconds)) {
            publish_best(r, false);
        }
    }

    // Hands batches to workers with free capacity, one request after the other (round robin).
    void dispatch() {
        if (running.empty() || workers.size() == 0) {
            return;
        }
        const double t = now();
        std::vector<std::pair<std::string, std::size_t>> room;  // worker, free batch slots
        for (const std::string& worker : workers.live()) {
            if (!reachable(worker, t)) {
                continue;
            }
            std::size_t held = 0;
            for (const std::string& id : running) {
                held += requests.at(id).scheduler->outstanding(worker);
            }
            if (workers.unresponsive(worker)) {
                probe(worker, t);
                continue;
            }
            const std::size_t capacity = workers.capacity(worker);
            if (held < capacity) {
                room.emplace_back(worker, capacity - held);
            }
        }
        // Breadth first: one batch per worker with room, then the next round, so that an
        // iteration of fewer batches than the workers' capacity is still spread over all of them.
        // An overdue batch goes to another worker with room before its holder may have it back
        // (with room to spare, the holder would otherwise be given its own lost batch again and
        // again, never marked unresponsive).
        // Every worker takes its own share first; only then may one with room to spare take
        // another's unsent share (a worker that left or does not get batches now).
        for (const auto& [others_shares, own_overdue] :
             {std::pair{false, false}, std::pair{true, false}, std::pair{true, true}}) {
            while (dispatch_round(room, t, own_overdue, others_shares)) {
            }
        }
    }

    // A batch written before the worker's CandidateBatch reader matched is lost (VOLATILE)
    // and only recovered by its deadline: a newly joined worker gets batches once its writer
    // matched a reader, or after a grace period.
    bool reachable(const std::string& worker, double t) const {
        const auto writer = batch_writers.find(worker);
        if (writer == batch_writers.end()) {
            return false;  // its writer could not be created (logged at join)
        }
        return writer->second->matched_readers() > 0 ||
               t - workers.joined_at(worker) >= kJoinGraceSeconds;
    }

    // Shares the session's pending iteration between the workers that can take batches now;
    // if none can yet (all just joined, or unresponsive), sized for all live workers' threads.
    void start_iteration(Request& r, std::uint64_t first_batch_id) {
        const std::vector<WorkerSlot> slots = serving_workers();
        if (slots.empty()) {
            r.scheduler->start_iteration(r.session->iteration(), r.session->pending(),
                                         first_batch_id, workers.total_threads());
        } else {
            r.scheduler->start_iteration(r.session->iteration(), r.session->pending(),
                                         first_batch_id, slots);
        }
    }

    // The workers an iteration starting now is shared between, in dispatch order.
    std::vector<WorkerSlot> serving_workers() const {
        const double t = now();
        std::vector<WorkerSlot> slots;
        for (const std::string& worker : workers.live()) {
            if (reachable(worker, t) && !workers.unresponsive(worker)) {
                slots.push_back({worker, std::max<std::size_t>(1, workers.threads(worker))});
            }
        }
        return slots;
    }

    // One batch to every worker in `room` that still has a free slot; false if none was sent.
    bool dispatch_round(std::vector<std::pair<std::string, std::size_t>>& room, double t,
                        bool own_overdue, bool others_shares) {
        bool sent = false;
        for (auto& [worker, free] : room) {
            if (free == 0 || workers.unresponsive(worker)) {
                continue;  // full, or found unresponsive during this round
            }
            Request* owner = nullptr;
            const WorkBatch* batch = next_batch(worker, t, own_overdue, others_shares, owner);
            if (batch == nullptr) {
                continue;
            }
            const std::string& holder = batch->overdue_holder;
            if (!holder.empty() && workers.mark_unresponsive(holder)) {
                spdlog::warn(
                    "worker '{}' let batch {} of request '{}' pass its deadline; it only gets "
                    "duplicate probes until it answers",
                    holder, batch->batch_id, owner->data.request_id);
            }
            send(*owner, *batch, worker);
            --free;
            sent = true;
        }
        return sent;
    }

    // The next batch for `worker` from the running requests in round-robin order (its request
    // in `owner`), or nullptr.
    const WorkBatch* next_batch(const std::string& worker, double t, bool own_overdue,
                                bool others_shares, Request*& owner) {
        for (std::size_t k = 0; k < running.size(); ++k) {
            const std::size_t index = (next_request + k) % running.size();
            Request& r = requests.at(running[index]);
            if (r.state != trajswarm_idl::RUNNING) {
                continue;
            }
            if (const WorkBatch* batch =
                    r.scheduler->dispatch(worker, t, own_overdue, others_shares)) {
                owner = &r;
                next_request = (index + 1) % running.size();
                return batch;
            }
        }
        return nullptr;
    }

    // An unresponsive worker gets, every kProbeSeconds, a copy of a batch another worker holds:
    // if it answers, it is back in service; the iteration never waits for it.
    void probe(const std::string& worker, double t) {
        for (const std::string& id : running) {
            const Request& r = requests.at(id);
            if (r.state != trajswarm_idl::RUNNING) {
                continue;
            }
            const WorkBatch* batch = r.scheduler->outstanding_batch();
            if (batch != nullptr && batch->assigned_worker != worker &&
                workers.take_probe(worker, t, kProbeSeconds)) {
                send(r, *batch, worker);
                return;
            }
        }
    }

    void send(const Request& r, const WorkBatch& b, const std::string& worker) {
        trajswarm_idl::CandidateBatch m;
        m.request_id(r.data.request_id);
        m.problem_revision(r.revision);
        m.iteration(b.iteration);
        m.batch_id(b.batch_id);
        m.assigned_worker(worker);
        m.candidate_ids(b.candidate_ids);
        m.dimension(b.dimension);
        m.values(b.values);
        const auto writer = batch_writers.find(worker);
        if (writer == batch_writers.end()) {
            return;  // not a live worker any more; the batch's deadline sends it elsewhere
        }
        try {
            writer->second->write(m);
        } catch (const std::exception& e) {
            // The batch stays assigned; its deadline sends it again.
            spdlog::warn("request '{}': batch {} not sent to '{}': {}", r.data.request_id,
                         b.batch_id, worker, e.what());
        }
    }

    // Counts one ignored sample and logs the first ten of each kind, then every 1000th.
    void note_ignored(const std::string& kind, const std::string& detail) {
        const std::uint64_t count = ++ignored[kind];
        if (count <= 10 || count % 1000 == 0) {
            spdlog::warn("ignored {}: {} ({} so far)", kind, detail, count);
        }
    }

    void on_worker_status(const trajswarm_idl::WorkerStatus& w, const dds::ParticipantId& from) {
        if (w.worker_id().empty() || w.worker_id().size() > dds::kMaxKeyLength) {
            return;
        }
        const auto [owner, first] = worker_owner.emplace(w.worker_id(), from);
        if (!first && owner->second != from) {
            note_ignored("a heartbeat from a participant that is not the worker",
                         "worker '" + w.worker_id() + "' is " + dds::to_string(owner->second) +
                             ", the heartbeat came from " + dds::to_string(from));
            return;
        }
        if (workers.heartbeat(w.worker_id(), w.threads(), w.state(), w.heartbeat_seq(),
                              w.evaluations_per_second(), now())) {
            spdlog::info("worker '{}' joined ({} threads); {} live", w.worker_id(), w.threads(),
                         workers.size());
            try {
                batch_writers[w.worker_id()] =
                    std::make_unique<dds::Writer<trajswarm_idl::CandidateBatch>>(
                        participant,
                        std::vector<std::string>{dds::worker_partition(w.worker_id())});
            } catch (const std::exception& e) {
                batch_writers.erase(w.worker_id());
                spdlog::error("worker '{}': no batch writer, it gets no work: {}", w.worker_id(),
                              e.what());
            }
        }
    }

    // Periodic: lost workers, wall-time budgets, waiting states, retention.
    void tick() {
        const double t = now();
        for (const std::string& gone : workers.expire(t)) {
            spdlog::warn("worker '{}' lost (no heartbeat for {} s or stopping); {} live", gone,
                         config.worker_timeout_seconds, workers.size());
            batch_writers.erase(gone);
            worker_owner.erase(gone);  // the id is free for the next participant to claim
            for (const std::string& id : running) {
                requests.at(id).scheduler->release_worker(gone);
            }
        }
        const std::vector<std::string> ids = running;
        for (const std::string& id : ids) {
            Request& r = requests.at(id);
            if (!r.active()) {
                continue;
            }
            if (r.session->check_wall_time(elapsed(r)) != StopReason::none) {
                finish(r);
                continue;
            }
            update_waiting(r);
            publish_progress_if_due(r);
            publish_best_if_due(r);
            if (r.state == trajswarm_idl::WAITING_FOR_WORKERS &&
                config.no_worker_timeout_seconds > 0 &&
                t - r.waiting_since > config.no_worker_timeout_seconds) {
                fail(r, "no worker appeared within " +
                            std::to_string(config.no_worker_timeout_seconds) + " s");
                continue;
            }
            if (t - r.last_status_time >= config.status_interval_seconds) {
                publish_status(r, r.state, r.reason);
            }
        }
        retire_finished(t);
        remove_old_records(t);
    }

    // Finished records older than --keep-finished leave the state directory (the request stays
    // known in memory until the coordinator stops).
    void remove_old_records(double t) {
        if (config.keep_finished_seconds <= 0)
            return;
        while (!finished_records.empty() &&
               t - finished_records.front().first > config.keep_finished_seconds) {
            const std::string id = finished_records.front().second;
            finished_records.pop_front();
            const auto it = requests.find(id);
            if (it != requests.end() && it->second.active())
                continue;  // not finished any more (cannot happen: ids are never reused)
            store.remove(id);
            spdlog::info("request '{}': finished record removed (--keep-finished {:g} s)", id,
                         config.keep_finished_seconds);
        }
    }

    // Finished requests' status, best and progress instances are retired (unregistered) after
    // the retention time, and the oldest first whenever more than max_retained_requests are
    // kept: every keyed writer holds at most kMaxKeyedInstances instances, and a full one refuses
    // every new request's status (what 1,024 requests did to a coordinator before).
    void retire_finished(double t) {
        while (!finished_order.empty()) {
            const auto it = requests.find(finished_order.front());
            if (it == requests.end() || it->second.disposed || !is_terminal(it->second.state)) {
                finished_order.pop_front();
                continue;
            }
            const bool expired = t - it->second.finished_at > config.retention_seconds;
            if (!expired && finished_order.size() <= config.max_retained_requests) {
                break;
            }
            dispose_instances(it->second);
            finished_order.pop_front();
        }
    }

    void dispose_instances(Request& r) {
        r.disposed = true;
        try {
            status_writer.retire(r.last_status);
            trajswarm_idl::BestTrajectory best;
            best.request_id(r.data.request_id);
            best_writer.retire(best);
            trajswarm_idl::Progress progress;
            progress.request_id(r.data.request_id);
            progress_writer.retire(progress);
        } catch (const std::exception& e) {
            spdlog::debug("request '{}': instances not disposed: {}", r.data.request_id, e.what());
        }
    }

    // --- restart ----------------------------------------------------------------------------

    void resume_checkpoints() {
        CheckpointStore::Loaded loaded = store.load_all();
        for (const std::string& problem : loaded.problems) {
            spdlog::error("checkpoint skipped: {}", problem);
        }
        for (Checkpoint& c : loaded.checkpoints) {
            const std::string id = c.request.request_id;
            if (id.empty() || requests.count(id) != 0) {
                continue;
            }
            if (c.finished) {
                const double age = store.age_seconds(id);
                if (config.keep_finished_seconds > 0 && age > config.keep_finished_seconds) {
                    spdlog::info(
                        "request '{}': finished record removed ({:.0f} s old; "
                        "--keep-finished {:g} s)",
                        id, age, config.keep_finished_seconds);
                    store.remove(id);
                    continue;
                }
                finished_records.emplace_back(now() - age, id);
            }
            Request& r = requests[id];
            r.data = std::move(c.request);
            r.fingerprint = request_fingerprint(r.data);
            r.revision = c.problem_revision + 1;  // in-flight answers of the last run are stale
            r.evaluation_seconds = c.evaluation_seconds;
            r.max_threads = c.max_worker_threads;
            try {
                r.session = PlanSession::restore(c.session);
            } catch (const std::exception& e) {
                spdlog::error("request '{}': checkpoint unusable: {}", id, e.what());
                r.state = trajswarm_idl::FAILED;
                r.reason = std::string("checkpoint unusable: ") + e.what();
                continue;
            }
            r.elapsed_offset = r.session->elapsed_seconds();
            r.started = now();
            if (c.finished) {
                // Known and done: answer re-deliveries with the final status, never run again.
                publish_final_from_record(r, static_cast<idl_state>(c.final_state), c.final_reason);
                continue;
            }
            try {
                r.model = std::move(validate_request(r.data, config.limits).model);
            } catch (const std::exception& e) {
                publish_status(r, trajswarm_idl::FAILED, std::string("cannot resume: ") + e.what(),
                               true);
                r.session.reset();
                continue;
            }
            r.scheduler = std::make_unique<BatchScheduler>(config.scheduler);
            refresh_best_breakdown(r);
            r.has_known_best = !r.session->optimizer().best().x.empty();
            r.known_best = r.session->optimizer().best().cost;
            publish_best(r, false);  // a watcher of the restarted coordinator sees it at once
            spdlog::info(
                "request '{}' resumed from its checkpoint at iteration {} ({} "
                "evaluations), problem revision {}",
                id, r.session->iteration(), r.session->evaluations(), r.revision);
            publish_status(r, trajswarm_idl::ACCEPTED, "resumed from checkpoint");
            start_run(r, c.next_batch_id);
        }
    }

    // Rebuilds the terminal status (with its summary) of a finished request's record; it is
    // only written when the request is delivered again.
    void publish_final_from_record(Request& r, idl_state state, const std::string& reason) {
        r.state = state;
        r.reason = reason;
        r.last_status = status_message(r, state, reason, r.session->elapsed_seconds());
        r.finished_at = now();
        r.session.reset();
    }

    // --- loop -------------------------------------------------------------------------------

    void run(const std::atomic<bool>& stop) {
        resume_checkpoints();
        std::sort(finished_records.begin(), finished_records.end());  // oldest first
        spdlog::info("coordinator serving (state directory '{}', {} request(s) resumed)",
                     store.directory(), running.size());
        double last_tick = -kInfinity;
        while (!stop.load()) {
            if (running.empty()) {
                // Nothing is active: sleep until a sample arrives (every reader rings the
                // doorbell) or the next tick is due, about 20 wake-ups a second instead of 500.
                const double until_tick =
                    std::clamp(last_tick + kTickSeconds - now(), 0.0, kTickSeconds);
                doorbell.wait(
                    std::chrono::milliseconds(static_cast<long>(std::ceil(until_tick * 1000.0))));
            } else if (auto evaluation = evaluation_reader.take_received(kPollPeriod)) {
                on_evaluation(evaluation->sample, evaluation->sender);
            }
            for (const auto& evaluation : evaluation_reader.take_all_received()) {
                on_evaluation(evaluation.sample, evaluation.sender);
            }
            for (const auto& status : worker_reader.take_all_received()) {
                on_worker_status(status.sample, status.sender);
            }
            for (const auto& request : request_reader.take_all_received()) {
                on_request(request.sample, request.sender);
            }
            for (const auto& cancel : cancel_reader.take_all_received()) {
                on_cancel(cancel.sample, cancel.sender);
            }
            if (now() - last_tick >= kTickSeconds) {
                last_tick = now();
                tick();
            }
            dispatch();
        }
        spdlog::info("coordinator stopping; {} unfinished request(s) stay checkpointed",
                     running.size());
    }

    CoordinatorConfig config;
    dds::ParticipantHandle participant;
    CheckpointStore store;
    WorkerRegistry workers;
    dds::Writer<trajswarm_idl::PlanStatus> status_writer;
    dds::Writer<trajswarm_idl::Problem> problem_writer;
    // One CandidateBatch writer per live worker, in that worker's partition: a batch reaches
    // only the worker it is for (one shared writer would wake every worker with every batch).
    std::map<std::string, std::unique_ptr<dds::Writer<trajswarm_idl::CandidateBatch>>>
        batch_writers;
    dds::Writer<trajswarm_idl::Progress> progress_writer;
    dds::Writer<trajswarm_idl::BestTrajectory> best_writer;
    dds::Doorbell doorbell;  // rung by every reader below; declared first, destroyed last
    dds::Reader<trajswarm_idl::PlanRequest> request_reader;
    dds::Reader<trajswarm_idl::CancelRequest> cancel_reader;
    dds::Reader<trajswarm_idl::EvaluationBatch> evaluation_reader;
    dds::Reader<trajswarm_idl::WorkerStatus> worker_reader;
    Clock::time_point epoch;

    std::map<std::string, Request> requests;  // every request id seen
    std::vector<std::string> running;         // active requests, in arrival order
    std::size_t next_request = 0;             // round-robin position in `running`
    // Cancels that arrived before their request, with their sender (at most kMaxEarlyCancels).
    std::map<std::string, dds::ParticipantId> cancelled_early;
    std::deque<std::string> finished_order;  // finished requests, oldest first (retirement)
    // Finished requests with a record on disk, with when they finished (now()), oldest first.
    std::deque<std::pair<double, std::string>> finished_records;
    // The participant each live worker id is bound to (at its first heartbeat): heartbeats and
    // answers under that id from any other participant are ignored.
    std::map<std::string, dds::ParticipantId> worker_owner;
    dds::ParticipantId own_id = dds::participant_id(*participant);
    // Ignored samples per reason, for rate-limited logs.
    std::map<std::string, std::uint64_t> ignored;
};

Coordinator::Coordinator(const CoordinatorConfig& config, dds::ParticipantHandle participant)
    : impl_(std::make_unique<Impl>(config, std::move(participant))) {}

Coordinator::~Coordinator() = default;

void Coordinator::run(const std::atomic<bool>& stop) {
    impl_->run(stop);
}

}  // namespace trajswarm::coordinator
