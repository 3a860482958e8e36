// The coordinator's checkpoints: one record per request, rewritten with every Progress (at most
// every progress interval, coordinator.cpp's publish_due) and when it finishes, and the resume of
// the unfinished ones when a coordinator starts.
#include <exception>
#include <memory>
#include <utility>

#include <spdlog/spdlog.h>

#include "coordinator_impl.hpp"
#include "trajswarm/core/byte_stream.hpp"

namespace trajswarm::coordinator {

void Coordinator::Impl::save_checkpoint(RequestRecord& r) {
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

void Coordinator::Impl::resume_checkpoints() {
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
                    "request '{}': finished record removed ({:.0f} s old; --keep-finished {:g} s)",
                    id, age, config.keep_finished_seconds);
                store.remove(id);
                continue;
            }
            finished_records.emplace_back(clock.now() - age, id);
        }
        RequestRecord& r = requests[id];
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
        r.started = clock.now();
        if (c.finished) {
            // Known and done: answer re-deliveries with the final status, never run again.
            restore_finished(r, static_cast<idl_state>(c.final_state), c.final_reason);
            continue;
        }
        try {
            r.model = std::move(validate_request(r.data, config.limits).model);
        } catch (const std::exception& e) {
            publisher.publish_status(r, trajswarm_idl::FAILED,
                                     std::string("cannot resume: ") + e.what(), true);
            r.session.reset();
            continue;
        }
        r.scheduler = std::make_unique<BatchScheduler>(config.scheduler);
        RequestPublisher::refresh_best_breakdown(r);
        r.has_known_best = !r.session->optimizer().best().x.empty();
        r.known_best = r.session->optimizer().best().cost;
        publisher.publish_best(r, false);  // a watcher of the restarted coordinator sees it at once
        spdlog::info(
            "request '{}' resumed from its checkpoint at iteration {} ({} evaluations), problem "
            "revision {}",
            id, r.session->iteration(), r.session->evaluations(), r.revision);
        publisher.publish_status(r, trajswarm_idl::ACCEPTED, "resumed from checkpoint");
        start_run(r, c.next_batch_id);
    }
}

// Rebuilds the terminal status (with its summary) of a finished request's record; it is only
// written when the request is delivered again.
void Coordinator::Impl::restore_finished(RequestRecord& r, idl_state state,
                                         const std::string& reason) {
    r.state = state;
    r.reason = reason;
    r.last_status =
        RequestPublisher::status_message(r, state, reason, r.session->elapsed_seconds());
    r.finished_at = clock.now();
    r.session.reset();
}

// Finished records older than --keep-finished leave the state directory (the request stays known
// in memory until the coordinator stops).
void Coordinator::Impl::remove_old_records(double t) {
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

}  // namespace trajswarm::coordinator
