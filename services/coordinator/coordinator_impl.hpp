#pragma once
// The coordinator's state and the request lifecycle that ties its parts together (internal to
// the coordinator library):
//  - RequestPublisher: what clients are told (status, progress, best, retirement);
//  - WorkDispatcher: the workers and who gets which batch;
//  - verify_best_claims: no forged cost becomes a result;
//  - CheckpointStore and coordinator_resume.cpp: checkpoints, and the resume at start;
//  - coordinator.cpp: requests arriving, running, finishing, and the loop.
// One thread: DDS listener threads only queue samples and ring the doorbell.
#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "checkpoint.hpp"
#include "coordinator.hpp"
#include "ignored_samples.hpp"
#include "request_publisher.hpp"
#include "request_record.hpp"
#include "trajswarm/dds/doorbell.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"
#include "work_dispatcher.hpp"

namespace trajswarm::coordinator {

struct Coordinator::Impl {
    Impl(const CoordinatorConfig& c, dds::ParticipantHandle p);

    // --- lifecycle (coordinator.cpp)
    void on_request(const trajswarm_idl::PlanRequest& wire, const dds::ParticipantId& from);
    void reject_duplicate(const PlanRequestData& data, const RequestRecord& original);
    void start_run(RequestRecord& r, std::uint64_t first_batch_id);
    void update_waiting(RequestRecord& r);
    void on_cancel(const trajswarm_idl::CancelRequest& c, const dds::ParticipantId& from);
    bool may_cancel(const RequestRecord& r, const dds::ParticipantId& from,
                    const std::string& token) const;
    void ignore_cancel(const RequestRecord& r, const dds::ParticipantId& from);
    void cancel(RequestRecord& r, const std::string& why);
    void fail(RequestRecord& r, const std::string& why);
    void finish(RequestRecord& r, const std::string& note = "",
                idl_state forced = trajswarm_idl::SUCCEEDED);
    void on_evaluation(const trajswarm_idl::EvaluationBatch& e, const dds::ParticipantId& from);
    void after_iteration(RequestRecord& r);
    void publish_due(RequestRecord& r);
    void tick();
    void retire_finished(double t);
    void on_request_writers(const std::vector<dds::WriterMatchEvent>& events);
    void cancel_orphans(double t);
    void run(const std::atomic<bool>& stop);
    std::size_t active_of(const dds::ParticipantId& who) const;
    trajswarm_idl::Problem problem_of(const RequestRecord& r) const;

    // --- checkpoints (coordinator_resume.cpp)
    void save_checkpoint(RequestRecord& r);
    void resume_checkpoints();
    void restore_finished(RequestRecord& r, idl_state state, const std::string& reason);
    void remove_old_records(double t);

    CoordinatorConfig config;
    dds::ParticipantHandle participant;
    CoordinatorClock clock;
    IgnoredSamples ignored;
    CheckpointStore store;
    RequestPublisher publisher;
    WorkDispatcher dispatcher;
    dds::Writer<trajswarm_idl::Problem> problem_writer;
    dds::Doorbell doorbell;  // rung by every reader below; declared first, destroyed last
    dds::Reader<trajswarm_idl::PlanRequest> request_reader;
    dds::Reader<trajswarm_idl::CancelRequest> cancel_reader;
    dds::Reader<trajswarm_idl::EvaluationBatch> evaluation_reader;
    dds::Reader<trajswarm_idl::WorkerStatus> worker_reader;

    std::map<std::string, RequestRecord> requests;  // every request id seen
    std::vector<std::string> running;               // active requests, in arrival order
    // Cancels that arrived before their request, with their sender and token (bounded).
    struct EarlyCancel {
        dds::ParticipantId sender{};
        std::string token;
    };
    std::map<std::string, EarlyCancel> cancelled_early;
    std::deque<std::string> finished_order;  // finished requests, oldest first (retirement)
    // Finished requests with a record on disk, with when they finished (clock), oldest first.
    std::deque<std::pair<double, std::string>> finished_records;
    // Submitting participants whose PlanRequest writer unmatched, and when (client_grace_seconds).
    std::map<dds::ParticipantId, double> clients_gone_at;
};

}  // namespace trajswarm::coordinator
