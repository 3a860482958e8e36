#pragma once
// Who does the work: the live workers (heartbeats, each worker id bound to the DDS participant of
// its first heartbeat), one CandidateBatch writer per worker in that worker's partition, and the
// dispatch of the running requests' batches to the workers with room, round robin over the
// requests. Knows nothing of the request lifecycle or of what clients are told.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ignored_samples.hpp"
#include "request_record.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/writer.hpp"
#include "worker_registry.hpp"

namespace trajswarm::coordinator {

class WorkDispatcher {
  public:
    WorkDispatcher(const dds::ParticipantHandle& participant, double worker_timeout_seconds,
                   std::size_t batches_per_thread, const CoordinatorClock& clock,
                   IgnoredSamples& ignored);

    // A heartbeat: a worker joins (gets its batch writer) or stays alive. Heartbeats under a
    // worker id bound to another participant are ignored.
    void on_worker_status(const trajswarm_idl::WorkerStatus& w, const dds::ParticipantId& from);
    // True if `from` is the participant bound to `worker` (only it may answer under that id).
    bool speaks_for(const std::string& worker, const dds::ParticipantId& from) const;
    // Workers lost since the last call (no heartbeat for the timeout, or stopping): their writers
    // and bindings are dropped, the caller releases their batches.
    std::vector<std::string> expire();

    // Shares r's pending iteration between the workers that can take batches now; if none can
    // yet (all just joined, or unresponsive), sized for all live workers' threads.
    void start_iteration(RequestRecord& r, std::uint64_t first_batch_id);
    // Hands batches of the running requests to workers with free capacity.
    void dispatch(const std::vector<std::string>& running,
                  std::map<std::string, RequestRecord>& requests);

    const WorkerRegistry& workers() const { return workers_; }
    WorkerRegistry& workers() { return workers_; }

  private:
    using Room = std::vector<std::pair<std::string, std::size_t>>;  // worker, free batch slots
    bool reachable(const std::string& worker, double t) const;
    std::vector<WorkerSlot> serving_workers() const;
    bool dispatch_round(Room& room, double t, DispatchPass pass,
                        const std::vector<std::string>& running,
                        std::map<std::string, RequestRecord>& requests);
    const WorkBatch* next_batch(const std::string& worker, double t, DispatchPass pass,
                                const std::vector<std::string>& running,
                                std::map<std::string, RequestRecord>& requests,
                                RequestRecord*& owner);
    void probe(const std::string& worker, double t, const std::vector<std::string>& running,
               const std::map<std::string, RequestRecord>& requests);
    void send(const RequestRecord& r, const WorkBatch& b, const std::string& worker);

    dds::ParticipantHandle participant_;
    const CoordinatorClock& clock_;
    IgnoredSamples& ignored_;
    WorkerRegistry workers_;
    // One CandidateBatch writer per live worker, in that worker's partition: a batch reaches only
    // the worker it is for (one shared writer would wake every worker with every batch).
    std::map<std::string, std::unique_ptr<dds::Writer<trajswarm_idl::CandidateBatch>>>
        batch_writers_;
    // The participant each live worker id is bound to (at its first heartbeat).
    std::map<std::string, dds::ParticipantId> worker_owner_;
    std::size_t next_request_ = 0;  // round-robin position in the running requests
};

}  // namespace trajswarm::coordinator
