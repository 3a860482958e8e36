#include "coordinator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "best_claims.hpp"
#include "coordinator_impl.hpp"
#include "protocol/cancel_token.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/wire_bounds.hpp"

namespace trajswarm::coordinator {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// How long the loop waits for an evaluation before looking at the other topics while a request
// is active (running or waiting for workers): dispatch also runs on this clock (batch
// deadlines, workers given room by a heartbeat). With none active it waits for a sample on any
// topic or for the next tick instead.
constexpr std::chrono::milliseconds kPollPeriod{2};
// Expiry, wall-time and status checks run at most this often (s).
constexpr double kTickSeconds = 0.05;
// A worker's claimed evaluation time is clamped to this (s): an absurd value must not push the
// deadlines to infinity.
constexpr double kMaxBatchSeconds = 3600.0;
// Cancels kept for requests not seen yet: a bound, so that a flood of them cannot grow memory.
constexpr std::size_t kMaxEarlyCancels = 1024;
// A finished request waits at most this long (s) for its readers' acknowledgments before it is
// retired anyway, and none waits once this many instances are held: the writers must never fill.
constexpr double kMaxAcknowledgmentWaitSeconds = 30.0;
constexpr std::size_t kForcedRetirementCount = dds::kMaxKeyedInstances * 7 / 8;

PublicationIntervals intervals_of(const CoordinatorConfig& c) {
    PublicationIntervals intervals;
    intervals.status_seconds = c.status_interval_seconds;
    intervals.progress_seconds = c.progress_interval_seconds;
    intervals.best_seconds = c.best_interval_seconds;
    return intervals;
}

// The scenario texts of a request that will not run (again): up to megabytes each. The
// fingerprint stays, so a re-delivery is still recognised.
void release_texts(RequestRecord& r) {
    std::string().swap(r.data.scenario_yaml);
    std::string().swap(r.data.robot_urdf);
}

}  // namespace

Coordinator::Impl::Impl(const CoordinatorConfig& c, dds::ParticipantHandle p)
    : config(c),
      participant(std::move(p)),
      store(c.state_directory),
      publisher(participant, intervals_of(c), clock),
      dispatcher(participant, c.worker_timeout_seconds, c.batches_per_thread, clock, ignored),
      problem_writer(participant),
      request_reader(participant, [this] { doorbell.ring(); }),
      cancel_reader(participant, [this] { doorbell.ring(); }),
      evaluation_reader(participant, [this] { doorbell.ring(); }),
      worker_reader(participant, [this] { doorbell.ring(); }) {
    request_reader.track_writers();
}

trajswarm_idl::Problem Coordinator::Impl::problem_of(const RequestRecord& r) const {
    trajswarm_idl::Problem p;
    p.request_id(r.data.request_id);
    p.revision(r.revision);
    p.scenario_yaml(r.data.scenario_yaml);
    p.robot_urdf(r.data.robot_urdf);
    p.acceleration_limits(r.data.acceleration_limits);
    p.dimension(static_cast<std::uint32_t>(r.model->dimension()));
    p.torque_limits(r.data.torque_limits);
    return p;
}

// --- arriving --------------------------------------------------------------------------------

// Active requests submitted by `who`.
std::size_t Coordinator::Impl::active_of(const dds::ParticipantId& who) const {
    std::size_t count = 0;
    for (const std::string& id : running) {
        const auto it = requests.find(id);
        count += it != requests.end() && it->second.submitter == who;
    }
    return count;
}

void Coordinator::Impl::on_request(const trajswarm_idl::PlanRequest& wire,
                                   const dds::ParticipantId& from) {
    PlanRequestData data = from_wire(wire);
    const std::string id = data.request_id;  // a copy: data is moved below
    if (id.empty()) {
        trajswarm_idl::PlanStatus s;
        s.state(trajswarm_idl::REJECTED);
        s.reason("empty request id");
        s.client_id(data.client_id);
        spdlog::warn("rejected a request of client '{}': empty request id", data.client_id);
        publisher.write_status(s);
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
        RequestRecord& original = known->second;
        if (original.fingerprint == fingerprint) {
            if (original.submitter == dds::ParticipantId{}) {
                original.submitter = from;  // resumed from a checkpoint: bound at re-delivery
            }
            // The same request again (durable re-delivery): keep answering with its status.
            if (is_terminal(original.state)) {
                publisher.write_status(original.last_status);
            }
            return;
        }
        if (original.submitter != from && data.client_id == original.data.client_id) {
            // Another participant under the original's client id: a rejection written with that
            // client id would end the original's client. Not answered at all. (Another client's
            // duplicate, with its own client id, is rejected as before.)
            ignored.note("a request reusing another participant's request id",
                         "'" + id + "' from " + dds::to_string(from));
            return;
        }
        reject_duplicate(data, original);
        return;
    }

    RequestRecord& r = requests[id];
    r.data = std::move(data);
    r.fingerprint = fingerprint;
    r.submitter = from;
    publisher.publish_status(r, trajswarm_idl::RECEIVED, "");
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
        spdlog::warn("request '{}' of client '{}' rejected: {}", id, r.data.client_id, e.what());
        publisher.publish_status(r, trajswarm_idl::REJECTED, e.what());
        r.finished_at = clock.now();
        release_texts(r);
        finished_order.push_back(id);
        return;
    }
    r.model = std::move(validated.model);
    r.session = std::move(validated.session);
    r.scheduler = std::make_unique<BatchScheduler>(config.scheduler);
    r.revision = 1;
    r.started = clock.now();
    r.waiting_since = r.started;
    spdlog::info(
        "request '{}' of client '{}' accepted: {} seed {}, {} evaluations at most, dimension {}",
        id, r.data.client_id, r.data.algorithm, r.data.seed,
        r.session->spec().budget.max_evaluations, r.model->dimension());
    publisher.publish_status(r, trajswarm_idl::ACCEPTED, "");
    start_run(r, 0);
    const auto early = cancelled_early.find(id);
    if (early != cancelled_early.end()) {
        const EarlyCancel c = early->second;
        cancelled_early.erase(early);
        if (may_cancel(r, c.sender, c.token)) {
            cancel(r, "cancelled before it started");
        } else {
            ignore_cancel(r, c.sender);
        }
    }
}

void Coordinator::Impl::reject_duplicate(const PlanRequestData& data,
                                         const RequestRecord& original) {
    const std::string reason = std::string(kDuplicateReasonPrefix) + " '" + data.request_id +
                               "': already " + state_name(original.state) + " for client '" +
                               original.data.client_id + "'";
    spdlog::warn("request of client '{}' rejected: {}", data.client_id, reason);
    trajswarm_idl::PlanStatus s;
    s.request_id(data.request_id);
    s.state(trajswarm_idl::REJECTED);
    s.reason(dds::truncated(reason, trajswarm_idl::REASON_MAX));
    s.client_id(data.client_id);
    publisher.write_status(s);
    // The instance is shared: put the original's state back for everyone else.
    publisher.write_status(original.last_status);
}

// Publishes the Problem, checkpoints and hands out the first (or resumed) iteration.
void Coordinator::Impl::start_run(RequestRecord& r, std::uint64_t first_batch_id) {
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
    dispatcher.start_iteration(r, first_batch_id);
    update_waiting(r);
}

void Coordinator::Impl::update_waiting(RequestRecord& r) {
    const std::size_t live = dispatcher.workers().size();
    if (live == 0 && r.state != trajswarm_idl::WAITING_FOR_WORKERS) {
        r.waiting_since = clock.now();
        publisher.publish_status(r, trajswarm_idl::WAITING_FOR_WORKERS, "no live worker");
        spdlog::info("request '{}' waits for workers", r.data.request_id);
    } else if (live > 0 && r.state != trajswarm_idl::RUNNING) {
        publisher.publish_status(r, trajswarm_idl::RUNNING, "");
    }
}

// --- ending ----------------------------------------------------------------------------------

void Coordinator::Impl::on_cancel(const trajswarm_idl::CancelRequest& c,
                                  const dds::ParticipantId& from) {
    const auto it = requests.find(c.request_id());
    if (it == requests.end()) {
        if (cancelled_early.size() < kMaxEarlyCancels) {
            // Its request may be on its way.
            cancelled_early.emplace(c.request_id(), EarlyCancel{from, c.cancel_token()});
        }
        return;
    }
    RequestRecord& r = it->second;
    if (!r.active()) {
        return;
    }
    if (!may_cancel(r, from, c.cancel_token())) {
        ignore_cancel(r, from);
        return;
    }
    if (r.submitter != from) {
        spdlog::info("request '{}': cancel from {} with the request's cancel token",
                     r.data.request_id, dds::to_string(from));
    }
    cancel(r, "cancelled by client '" + c.client_id() + "'");
}

// A cancel counts from the participant that submitted the request (bound at first contact, or at
// re-delivery after a restart), or from anyone holding the token whose digest the request
// carries (`trajswarm cancel`, another participant).
bool Coordinator::Impl::may_cancel(const RequestRecord& r, const dds::ParticipantId& from,
                                   const std::string& token) const {
    return (r.submitter != dds::ParticipantId{} && r.submitter == from) ||
           cancel_token_matches(token, r.data.cancel_token_digest);
}

void Coordinator::Impl::ignore_cancel(const RequestRecord& r, const dds::ParticipantId& from) {
    ignored.note(
        "a cancel from a participant that is not the submitter, without the request's token",
        "request '" + r.data.request_id + "', cancel from " + dds::to_string(from) +
            ", submitted by " + dds::to_string(r.submitter));
}

void Coordinator::Impl::cancel(RequestRecord& r, const std::string& why) {
    spdlog::info("request '{}' {} at iteration {}", r.data.request_id, why, r.session->iteration());
    r.session->cancel();
    finish(r, why);
}

void Coordinator::Impl::fail(RequestRecord& r, const std::string& why) {
    spdlog::error("request '{}' failed: {}", r.data.request_id, why);
    if (r.session && !r.session->stopped()) {
        r.session->cancel();
    }
    finish(r, why, trajswarm_idl::FAILED);
}

// Final best, terminal status with summary, Problem disposed, done record written.
void Coordinator::Impl::finish(RequestRecord& r, const std::string& note, idl_state forced) {
    r.stopped_elapsed = r.elapsed(clock.now());  // the exports below are not the optimisation's
    const StopReason reason = r.session->stop_reason();
    idl_state state = forced;
    if (forced == trajswarm_idl::SUCCEEDED && reason == StopReason::cancelled) {
        state = trajswarm_idl::CANCELLED;
    }
    if (r.progress_publication.pending) {
        // The last iteration's, if the rate limit held it back.
        publisher.publish_progress(r, dispatcher.workers().size());
    }
    publisher.publish_best(r, true);
    const std::string why = note.empty() ? to_string(reason) : note;
    publisher.publish_status(r, state, why, true);
    spdlog::info("request '{}' {}: {} after {} evaluations, best cost {:.6g}", r.data.request_id,
                 state_name(state), to_string(reason), r.session->evaluations(),
                 r.session->optimizer().best().cost);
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
    finished_records.emplace_back(clock.now(), r.data.request_id);
    running.erase(std::remove(running.begin(), running.end(), r.data.request_id), running.end());
    r.finished_at = clock.now();
    r.scheduler.reset();
    r.claim_workspace.reset();  // before the model it belongs to
    r.model.reset();
    r.session.reset();
    r.checkpoint = Checkpoint();  // its buffers: the record on disk is final
    release_texts(r);
    finished_order.push_back(r.data.request_id);
}

// --- working ---------------------------------------------------------------------------------

void Coordinator::Impl::on_evaluation(const trajswarm_idl::EvaluationBatch& e,
                                      const dds::ParticipantId& from) {
    const auto it = requests.find(e.request_id());
    if (it == requests.end() || !it->second.active()) {
        return;
    }
    // Only the participant bound to the worker id may answer under it.
    if (!dispatcher.speaks_for(e.worker_id(), from)) {
        ignored.note("an answer from a participant that is not the worker it names",
                     "request '" + e.request_id() + "' batch " + std::to_string(e.batch_id()) +
                         " under '" + e.worker_id() + "' from " + dds::to_string(from));
        return;
    }
    RequestRecord& r = it->second;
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
    WorkerRegistry& workers = dispatcher.workers();
    if (workers.mark_responsive(e.worker_id())) {
        spdlog::info("worker '{}' answered again: back in service", e.worker_id());
    }
    double seconds = e.evaluation_seconds();
    seconds = std::isfinite(seconds) ? std::clamp(seconds, 0.0, kMaxBatchSeconds) : 0.0;
    if (!r.scheduler->record(e.batch_id(), e.candidate_ids(), seconds, e.worker_id(),
                             std::max<std::uint32_t>(1, workers.threads(e.worker_id())))) {
        return;  // duplicate, late (other iteration) or not matching the batch
    }
    r.evaluation_seconds += seconds;
    ++r.answered_by[e.worker_id()];
    // The session holds the iteration's results until all have arrived; then the claims that
    // would become the best are checked (best_claims.hpp) before the optimiser sees them.
    const PlanSession& session = *r.session;
    const auto verify = [&](const std::vector<std::uint64_t>& ids,
                            std::vector<CostBreakdown>& claims) {
        verify_best_claims(*r.model, session, ids, claims, r.data.request_id, r.claim_workspace);
    };
    bool completed = false;
    try {
        completed = r.session->tell(e.candidate_ids(), results, r.elapsed(clock.now()), verify);
    } catch (const std::exception& error) {
        fail(r, std::string("internal error while telling results: ") + error.what());
        return;
    }
    if (completed) {
        after_iteration(r);
    }
}

void Coordinator::Impl::after_iteration(RequestRecord& r) {
    r.max_threads = std::max(r.max_threads, dispatcher.workers().total_threads());
    const double best = r.session->optimizer().best().cost;
    const bool improved = !r.has_known_best || best < r.known_best;
    if (improved) {
        r.has_known_best = true;
        r.known_best = best;
        RequestPublisher::refresh_best_breakdown(r);
    }
    if (r.session->stopped()) {
        publisher.publish_progress(r, dispatcher.workers().size());
        finish(r);
        return;
    }
    // Workers first: the next iteration's batches go out before the bookkeeping below.
    dispatcher.start_iteration(r, r.scheduler->next_batch_id());
    dispatcher.dispatch(running, requests);
    r.progress_publication.pending = true;
    if (improved) {
        r.best_publication.pending = true;
    }
    publish_due(r);
    publisher.refresh_status(r);
}

// Progress and best as their rate limits allow, and the checkpoint with each Progress, written
// just before it: a restart never resumes behind an iteration a client was shown, and a fast
// request is checkpointed at most every progress interval instead of after every iteration (the
// snapshot holds the whole population: at population 256, about 300 KB encoded, checksummed and
// written per iteration, on a core the workers share).
void Coordinator::Impl::publish_due(RequestRecord& r) {
    if (r.progress_publication.due(clock.now(), config.progress_interval_seconds)) {
        save_checkpoint(r);
    }
    publisher.publish_due(r, dispatcher.workers().size());
}

// --- the loop --------------------------------------------------------------------------------

// Periodic: lost workers, wall-time budgets, waiting states, retention.
void Coordinator::Impl::tick() {
    const double t = clock.now();
    for (const std::string& gone : dispatcher.expire()) {
        spdlog::warn("worker '{}' lost (no heartbeat for {} s or stopping); {} live", gone,
                     config.worker_timeout_seconds, dispatcher.workers().size());
        for (const std::string& id : running) {
            requests.at(id).scheduler->release_worker(gone);
        }
    }
    const std::vector<std::string> ids = running;
    for (const std::string& id : ids) {
        RequestRecord& r = requests.at(id);
        if (!r.active()) {
            continue;
        }
        if (r.session->check_wall_time(r.elapsed(clock.now())) != StopReason::none) {
            finish(r);
            continue;
        }
        update_waiting(r);
        publish_due(r);
        if (r.state == trajswarm_idl::WAITING_FOR_WORKERS && config.no_worker_timeout_seconds > 0 &&
            t - r.waiting_since > config.no_worker_timeout_seconds) {
            fail(r, "no worker appeared within " +
                        std::to_string(config.no_worker_timeout_seconds) + " s");
            continue;
        }
        publisher.refresh_status(r);
    }
    cancel_orphans(t);
    retire_finished(t);
    remove_old_records(t);
}

// A submitting participant whose request writer left may be gone for good (it exited or died):
// its running requests are cancelled once client_grace_seconds have passed without the writer
// matching again (cancel_orphans, from the tick).
void Coordinator::Impl::on_request_writers(const std::vector<dds::WriterMatchEvent>& events) {
    for (const dds::WriterMatchEvent& event : events) {
        if (event.matched) {
            clients_gone_at.erase(event.participant);
        } else if (config.client_grace_seconds > 0 && active_of(event.participant) > 0) {
            clients_gone_at.emplace(event.participant, clock.now());
        }
    }
}

void Coordinator::Impl::cancel_orphans(double t) {
    for (auto it = clients_gone_at.begin(); it != clients_gone_at.end();) {
        if (t - it->second < config.client_grace_seconds) {
            ++it;
            continue;
        }
        const dds::ParticipantId gone = it->first;
        it = clients_gone_at.erase(it);
        const std::vector<std::string> ids = running;
        for (const std::string& id : ids) {
            RequestRecord& r = requests.at(id);
            if (r.active() && r.submitter == gone) {
                cancel(r, "cancelled: its client is gone (participant " + dds::to_string(gone) +
                              " left " + std::to_string(config.client_grace_seconds) +
                              " s ago or more)");
            }
        }
    }
}

// Finished requests' status, best and progress instances are retired (unregistered) after the
// retention time, and the oldest first whenever more than max_retained_requests are kept: every
// keyed writer holds at most kMaxKeyedInstances instances, and a full one refuses every new
// request's status (what 1,024 requests did to a coordinator before). A request is retired only
// once every reader acknowledged its final status (the unregister would evict it from the
// writer's only slot), unless that takes longer than kMaxAcknowledgmentWaitSeconds (a reader
// that never acknowledges is unmatched after its lease anyway) or the writers are near full.
void Coordinator::Impl::retire_finished(double t) {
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
        const bool overdue = t - it->second.finished_at > kMaxAcknowledgmentWaitSeconds;
        const bool near_full = finished_order.size() + running.size() >= kForcedRetirementCount;
        if (!overdue && !near_full && !publisher.delivered(it->second)) {
            break;  // a reader still lags: the oldest stays, and so does every younger one
        }
        publisher.retire(it->second);
        finished_order.pop_front();
    }
}

void Coordinator::Impl::run(const std::atomic<bool>& stop) {
    resume_checkpoints();
    std::sort(finished_records.begin(), finished_records.end());  // oldest first
    spdlog::info("coordinator serving (state directory '{}', {} request(s) resumed)",
                 store.directory(), running.size());
    double last_tick = -kInfinity;
    while (!stop.load()) {
        if (running.empty()) {
            // Nothing is active: sleep until a sample arrives (every reader rings the doorbell)
            // or the next tick is due, about 20 wake-ups a second instead of 500.
            const double until_tick =
                std::clamp(last_tick + kTickSeconds - clock.now(), 0.0, kTickSeconds);
            doorbell.wait(
                std::chrono::milliseconds(static_cast<long>(std::ceil(until_tick * 1000.0))));
        } else if (auto evaluation = evaluation_reader.take_received(kPollPeriod)) {
            on_evaluation(evaluation->sample, evaluation->sender);
        }
        for (const auto& evaluation : evaluation_reader.take_all_received()) {
            on_evaluation(evaluation.sample, evaluation.sender);
        }
        for (const auto& status : worker_reader.take_all_received()) {
            dispatcher.on_worker_status(status.sample, status.sender);
        }
        for (const auto& request : request_reader.take_all_received()) {
            on_request(request.sample, request.sender);
        }
        for (const auto& cancel : cancel_reader.take_all_received()) {
            on_cancel(cancel.sample, cancel.sender);
        }
        on_request_writers(request_reader.take_writer_events());
        if (clock.now() - last_tick >= kTickSeconds) {
            last_tick = clock.now();
            tick();
        }
        dispatcher.dispatch(running, requests);
    }
    spdlog::info("coordinator stopping; {} unfinished request(s) stay checkpointed",
                 running.size());
}

Coordinator::Coordinator(const CoordinatorConfig& config, dds::ParticipantHandle participant)
    : impl_(std::make_unique<Impl>(config, std::move(participant))) {}

Coordinator::~Coordinator() = default;

void Coordinator::run(const std::atomic<bool>& stop) {
    impl_->run(stop);
}

}  // namespace trajswarm::coordinator
