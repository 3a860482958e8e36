#include "work_dispatcher.hpp"

#include <algorithm>
#include <exception>

#include <spdlog/spdlog.h>

#include "trajswarm/dds/topics.hpp"
#include "trajswarm/dds/wire_bounds.hpp"

namespace trajswarm::coordinator {
namespace {

// How often an unresponsive worker gets a duplicate batch to prove it hears the coordinator.
constexpr double kProbeSeconds = 2.0;
// A new worker whose batch reader may not be matched yet gets batches after this long (s).
constexpr double kJoinGraceSeconds = 1.0;

}  // namespace

WorkDispatcher::WorkDispatcher(const dds::ParticipantHandle& participant,
                               double worker_timeout_seconds, std::size_t batches_per_thread,
                               const CoordinatorClock& clock, IgnoredSamples& ignored)
    : participant_(participant),
      clock_(clock),
      ignored_(ignored),
      workers_(worker_timeout_seconds, batches_per_thread) {}

void WorkDispatcher::on_worker_status(const trajswarm_idl::WorkerStatus& w,
                                      const dds::ParticipantId& from) {
    if (w.worker_id().empty() || w.worker_id().size() > dds::kMaxKeyLength) {
        return;
    }
    const auto [owner, first] = worker_owner_.emplace(w.worker_id(), from);
    if (!first && owner->second != from) {
        ignored_.note("a heartbeat from a participant that is not the worker",
                      "worker '" + w.worker_id() + "' is " + dds::to_string(owner->second) +
                          ", the heartbeat came from " + dds::to_string(from));
        return;
    }
    if (workers_.heartbeat(w.worker_id(), w.threads(), w.state(), w.heartbeat_seq(),
                           w.evaluations_per_second(), clock_.now())) {
        spdlog::info("worker '{}' joined ({} threads); {} live", w.worker_id(), w.threads(),
                     workers_.size());
        try {
            batch_writers_[w.worker_id()] =
                std::make_unique<dds::Writer<trajswarm_idl::CandidateBatch>>(
                    participant_, std::vector<std::string>{dds::worker_partition(w.worker_id())});
        } catch (const std::exception& e) {
            batch_writers_.erase(w.worker_id());
            spdlog::error("worker '{}': no batch writer, it gets no work: {}", w.worker_id(),
                          e.what());
        }
    }
}

bool WorkDispatcher::speaks_for(const std::string& worker, const dds::ParticipantId& from) const {
    const auto owner = worker_owner_.find(worker);
    return owner != worker_owner_.end() && owner->second == from;
}

std::vector<std::string> WorkDispatcher::expire() {
    std::vector<std::string> gone = workers_.expire(clock_.now());
    for (const std::string& worker : gone) {
        batch_writers_.erase(worker);
        worker_owner_.erase(worker);  // the id is free for the next participant to claim
    }
    return gone;
}

// A batch written before the worker's CandidateBatch reader matched is lost (VOLATILE) and only
// recovered by its deadline: a newly joined worker gets batches once its writer matched a reader,
// or after a grace period.
bool WorkDispatcher::reachable(const std::string& worker, double t) const {
    const auto writer = batch_writers_.find(worker);
    if (writer == batch_writers_.end()) {
        return false;  // its writer could not be created (logged at join)
    }
    return writer->second->matched_readers() > 0 ||
           t - workers_.joined_at(worker) >= kJoinGraceSeconds;
}

void WorkDispatcher::start_iteration(RequestRecord& r, std::uint64_t first_batch_id) {
    const std::vector<WorkerSlot> slots = serving_workers();
    if (slots.empty()) {
        r.scheduler->start_iteration(r.session->iteration(), r.session->pending(), first_batch_id,
                                     workers_.total_threads());
    } else {
        r.scheduler->start_iteration(r.session->iteration(), r.session->pending(), first_batch_id,
                                     slots);
    }
}

// The workers an iteration starting now is shared between, in dispatch order.
std::vector<WorkerSlot> WorkDispatcher::serving_workers() const {
    const double t = clock_.now();
    std::vector<WorkerSlot> slots;
    for (const std::string& worker : workers_.live()) {
        if (reachable(worker, t) && !workers_.unresponsive(worker)) {
            slots.push_back({worker, std::max<std::size_t>(1, workers_.threads(worker))});
        }
    }
    return slots;
}

void WorkDispatcher::dispatch(const std::vector<std::string>& running,
                              std::map<std::string, RequestRecord>& requests) {
    if (running.empty() || workers_.size() == 0) {
        return;
    }
    const double t = clock_.now();
    Room room;
    for (const std::string& worker : workers_.live()) {
        if (!reachable(worker, t)) {
            continue;
        }
        std::size_t held = 0;
        for (const std::string& id : running) {
            held += requests.at(id).scheduler->outstanding(worker);
        }
        if (workers_.unresponsive(worker)) {
            probe(worker, t, running, requests);
            continue;
        }
        const std::size_t capacity = workers_.capacity(worker);
        if (held < capacity) {
            room.emplace_back(worker, capacity - held);
        }
    }
    // Breadth first: one batch per worker with room, then the next round, so that an iteration
    // of fewer batches than the workers' capacity is still spread over all of them. An overdue
    // batch goes to another worker with room before its holder may have it back (with room to
    // spare, the holder would otherwise be given its own lost batch again and again, never
    // marked unresponsive).
    for (const DispatchPass pass :
         {DispatchPass::kOwnShare, DispatchPass::kOthersShares, DispatchPass::kAnyOverdue}) {
        while (dispatch_round(room, t, pass, running, requests)) {
        }
    }
}

// One batch to every worker in `room` that still has a free slot; false if none was sent.
bool WorkDispatcher::dispatch_round(Room& room, double t, DispatchPass pass,
                                    const std::vector<std::string>& running,
                                    std::map<std::string, RequestRecord>& requests) {
    bool sent = false;
    for (auto& [worker, free] : room) {
        if (free == 0 || workers_.unresponsive(worker)) {
            continue;  // full, or found unresponsive during this round
        }
        RequestRecord* owner = nullptr;
        const WorkBatch* batch = next_batch(worker, t, pass, running, requests, owner);
        if (batch == nullptr) {
            continue;
        }
        const std::string& holder = batch->overdue_holder;
        if (!holder.empty() && workers_.mark_unresponsive(holder)) {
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

// The next batch for `worker` from the running requests in round-robin order (its request in
// `owner`), or nullptr.
const WorkBatch* WorkDispatcher::next_batch(const std::string& worker, double t, DispatchPass pass,
                                            const std::vector<std::string>& running,
                                            std::map<std::string, RequestRecord>& requests,
                                            RequestRecord*& owner) {
    for (std::size_t k = 0; k < running.size(); ++k) {
        const std::size_t index = (next_request_ + k) % running.size();
        RequestRecord& r = requests.at(running[index]);
        if (r.state != trajswarm_idl::RUNNING) {
            continue;
        }
        if (const WorkBatch* batch = r.scheduler->dispatch(worker, t, pass)) {
            owner = &r;
            next_request_ = (index + 1) % running.size();
            return batch;
        }
    }
    return nullptr;
}

// An unresponsive worker gets, every kProbeSeconds, a copy of a batch another worker holds: if it
// answers, it is back in service; the iteration never waits for it.
void WorkDispatcher::probe(const std::string& worker, double t,
                           const std::vector<std::string>& running,
                           const std::map<std::string, RequestRecord>& requests) {
    for (const std::string& id : running) {
        const RequestRecord& r = requests.at(id);
        if (r.state != trajswarm_idl::RUNNING) {
            continue;
        }
        const WorkBatch* batch = r.scheduler->outstanding_batch();
        if (batch != nullptr && batch->assigned_worker != worker &&
            workers_.take_probe(worker, t, kProbeSeconds)) {
            send(r, *batch, worker);
            return;
        }
    }
}

void WorkDispatcher::send(const RequestRecord& r, const WorkBatch& b, const std::string& worker) {
    const auto writer = batch_writers_.find(worker);
    if (writer == batch_writers_.end()) {
        return;  // not a live worker any more; the batch's deadline sends it elsewhere
    }
    trajswarm_idl::CandidateBatch m;
    m.request_id(r.data.request_id);
    m.problem_revision(r.revision);
    m.iteration(b.iteration);
    m.batch_id(b.batch_id);
    m.assigned_worker(worker);
    m.candidate_ids(b.candidate_ids);
    m.dimension(b.dimension);
    m.values(b.values);
    try {
        writer->second->write(m);
    } catch (const std::exception& e) {
        // The batch stays assigned; its deadline sends it again.
        spdlog::warn("request '{}': batch {} not sent to '{}': {}", r.data.request_id, b.batch_id,
                     worker, e.what());
    }
}

}  // namespace trajswarm::coordinator
