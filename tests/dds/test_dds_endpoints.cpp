// Topics, QoS classes and the typed Writer/Reader wrappers inside one process.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/topics.hpp"
#include "trajswarm/dds/writer.hpp"

namespace trajswarm::dds {
namespace {

using std::chrono::milliseconds;

constexpr int kDomain = 207;

ParticipantHandle participant(const std::string& name) {
    DdsSettings settings;
    settings.domain = kDomain;
    settings.profile_path = TRAJSWARM_DEPLOY_DIR "/dds/loopback.xml";
    return make_participant(settings, name);
}

trajswarm_idl::Problem problem(const std::string& request_id, std::uint64_t revision) {
    trajswarm_idl::Problem p;
    p.request_id(request_id);
    p.revision(revision);
    p.dimension(static_cast<std::uint32_t>(10 + revision));
    p.acceleration_limits({1.5, 2.5, static_cast<double>(revision)});
    p.torque_limits({970.0, static_cast<double>(revision)});
    return p;
}

template <typename T>
void expect_endpoints(const ParticipantHandle& p) {
    // Throws if Fast DDS rejects the QoS class (e.g. inconsistent resource limits).
    Writer<T> writer(p);
    Reader<T> reader(p);
    EXPECT_TRUE(writer.wait_for_readers(1, milliseconds(5000))) << TopicTraits<T>::name;
    EXPECT_TRUE(reader.wait_for_writers(1, milliseconds(5000))) << TopicTraits<T>::name;
}

TEST(DdsEndpoints, EveryTopicHasAWorkingWriterAndReader) {
    auto p = participant("endpoints_all");
    const Topics topics = create_topics(*p);
    EXPECT_EQ(topics.plan_request->get_name(), "trajswarm/plan_request");
    EXPECT_EQ(topics.candidate_batch->get_type_name(), "trajswarm_idl::CandidateBatch");
    EXPECT_EQ(topics.worker_status->get_name(), "trajswarm/worker_status");
    // Creating them again finds the same topics.
    EXPECT_EQ(create_topics(*p).problem, topics.problem);
    expect_endpoints<trajswarm_idl::PlanRequest>(p);
    expect_endpoints<trajswarm_idl::PlanStatus>(p);
    expect_endpoints<trajswarm_idl::Problem>(p);
    expect_endpoints<trajswarm_idl::CandidateBatch>(p);
    expect_endpoints<trajswarm_idl::EvaluationBatch>(p);
    expect_endpoints<trajswarm_idl::Progress>(p);
    expect_endpoints<trajswarm_idl::BestTrajectory>(p);
    expect_endpoints<trajswarm_idl::CancelRequest>(p);
    expect_endpoints<trajswarm_idl::WorkerStatus>(p);
}

TEST(DdsEndpoints, QosClassesHaveConsistentHistories) {
    for (QosClass c :
         {QosClass::kRequest, QosClass::kLatestState, QosClass::kPeriodic, QosClass::kWorkStream}) {
        const auto w = writer_qos(c);
        const auto r = reader_qos(c);
        EXPECT_EQ(w.reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
        EXPECT_EQ(r.reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
        EXPECT_EQ(w.durability().kind, r.durability().kind);
        EXPECT_GE(w.resource_limits().max_samples,
                  w.resource_limits().max_instances * w.resource_limits().max_samples_per_instance);
        EXPECT_GE(r.resource_limits().max_samples,
                  r.resource_limits().max_instances * r.resource_limits().max_samples_per_instance);
        EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod.nanosec,
                  kHeartbeatPeriodNanoseconds);
    }
    EXPECT_EQ(writer_qos(QosClass::kLatestState).durability().kind,
              eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS);
    EXPECT_EQ(writer_qos(QosClass::kWorkStream).history().depth, kWorkStreamDepth);
    const auto work = writer_qos(QosClass::kWorkStream);
    EXPECT_EQ(work.reliable_writer_qos().times.nackSupressionDuration.seconds, 0);
    EXPECT_EQ(work.reliable_writer_qos().times.nackSupressionDuration.nanosec,
              kWorkStreamNackSuppressionNanoseconds);
    EXPECT_LT(kWorkStreamNackSuppressionNanoseconds, kHeartbeatPeriodNanoseconds);
    const auto state = writer_qos(QosClass::kLatestState);
    EXPECT_EQ(state.reliable_writer_qos().times.nackSupressionDuration.seconds, 0);
    EXPECT_EQ(state.reliable_writer_qos().times.nackSupressionDuration.nanosec, 0u);
}

// KEEP_LAST 1 per instance + TRANSIENT_LOCAL: a late reader gets the newest sample of each live
// instance, and nothing of a disposed one.
TEST(DdsEndpoints, LateReaderGetsNewestSamplePerLiveInstance) {
    auto p = participant("endpoints_late");
    Writer<trajswarm_idl::Problem> writer(p);
    writer.write(problem("a", 1));
    writer.write(problem("a", 2));
    writer.write(problem("b", 1));
    writer.write(problem("c", 5));
    writer.dispose(problem("c", 5));

    Reader<trajswarm_idl::Problem> late(p);
    std::map<std::string, std::uint64_t> seen;
    while (auto sample = late.take(milliseconds(seen.size() < 2 ? 5000 : 300))) {
        EXPECT_EQ(seen.count(sample->request_id()), 0u) << "twice: " << sample->request_id();
        seen[sample->request_id()] = sample->revision();
        EXPECT_EQ(sample->dimension(), 10 + sample->revision());
        EXPECT_EQ(sample->acceleration_limits(),
                  (std::vector<double>{1.5, 2.5, static_cast<double>(sample->revision())}));
        EXPECT_EQ(sample->torque_limits(),
                  (std::vector<double>{970.0, static_cast<double>(sample->revision())}));
    }
    EXPECT_EQ(seen, (std::map<std::string, std::uint64_t>{{"a", 2}, {"b", 1}}));
}

TEST(DdsEndpoints, VolatileBatchesArriveInOrderAfterMatching) {
    auto p = participant("endpoints_batches");
    Writer<trajswarm_idl::CandidateBatch> writer(p);
    Reader<trajswarm_idl::CandidateBatch> reader(p);
    ASSERT_TRUE(writer.wait_for_readers(1, milliseconds(5000)));
    for (std::uint64_t id = 0; id < 100; ++id) {
        trajswarm_idl::CandidateBatch batch;
        batch.batch_id(id);
        batch.values(std::vector<double>(64 * 40, static_cast<double>(id) + 0.5));
        writer.write(batch);
    }
    for (std::uint64_t id = 0; id < 100; ++id) {
        const auto batch = reader.take(milliseconds(5000));
        ASSERT_TRUE(batch) << "batch " << id << " missing";
        EXPECT_EQ(batch->batch_id(), id);
        ASSERT_EQ(batch->values().size(), 64u * 40u);
        EXPECT_EQ(batch->values().back(), static_cast<double>(id) + 0.5);
    }
    EXPECT_FALSE(reader.take(milliseconds(100)));
}

// A participant index whose shared-memory port file exists (e.g. left by a process killed with
// SIGKILL) is skipped: a successor reopening it was sometimes never delivered to again.
TEST(DdsEndpoints, ParticipantIndexSkipsExistingPortFiles) {
    auto first = participant("index_first");
    const std::int32_t taken = first->get_qos().wire_protocol().participant_id;
    ASSERT_GE(taken, 0);
    // A stale port file for the next index, as a killed process leaves it.
    const auto& port = first->get_qos().wire_protocol().port;
    const std::uint32_t next_port = port.portBase + port.domainIDGain * kDomain + port.offsetd3 +
                                    port.participantIDGain * static_cast<std::uint32_t>(taken + 1);
    const std::string stale = "/dev/shm/fastrtps_port" + std::to_string(next_port);
    ASSERT_FALSE(std::ifstream(stale).good()) << stale << " exists already";
    std::ofstream(stale) << "stale";
    auto second = participant("index_second");
    const std::int32_t chosen = second->get_qos().wire_protocol().participant_id;
    std::remove(stale.c_str());
    EXPECT_GT(chosen, taken + 1) << "reused the index of " << stale;
    // Both still talk to each other.
    Writer<trajswarm_idl::PlanStatus> writer(first);
    Reader<trajswarm_idl::PlanStatus> reader(second);
    EXPECT_TRUE(writer.wait_for_readers(1, milliseconds(5000)));
}

TEST(DdsEndpoints, WorkerPartitionNamesAreDistinctAndWildcardFree) {
    EXPECT_EQ(worker_partition("w1"), "trajswarm.worker.7731");
    EXPECT_EQ(worker_partition(""), "trajswarm.worker.");
    EXPECT_NE(worker_partition("a*"), worker_partition("a?"));
    const std::string awkward = worker_partition("*?[]\\ \xff");
    EXPECT_EQ(awkward.find_first_of("*?[]\\ "), std::string::npos) << awkward;
}

// The coordinator writes each worker's batches in that worker's partition; a worker reads its
// own partition and the default one. A batch for one worker must not reach another.
TEST(DdsEndpoints, PartitionedBatchesReachOnlyTheirWorker) {
    auto p = participant("endpoints_partitions");
    Writer<trajswarm_idl::CandidateBatch> to_a(p, std::vector<std::string>{worker_partition("a")});
    Writer<trajswarm_idl::CandidateBatch> to_everyone(p);
    Reader<trajswarm_idl::CandidateBatch> a(p, nullptr, {"", worker_partition("a")});
    Reader<trajswarm_idl::CandidateBatch> b(p, nullptr, {"", worker_partition("b")});
    ASSERT_TRUE(to_everyone.wait_for_readers(2, milliseconds(5000)));
    ASSERT_TRUE(to_a.wait_for_readers(1, milliseconds(5000)));
    ASSERT_TRUE(a.wait_for_writers(2, milliseconds(5000)));
    ASSERT_TRUE(b.wait_for_writers(1, milliseconds(5000)));
    std::this_thread::sleep_for(milliseconds(200));  // a wrong match would show up by now
    EXPECT_EQ(to_a.matched_readers(), 1u);
    EXPECT_EQ(b.matched_writers(), 1u);

    trajswarm_idl::CandidateBatch batch;
    batch.batch_id(1);
    batch.assigned_worker("a");
    to_a.write(batch);
    batch.batch_id(2);
    batch.assigned_worker("");
    to_everyone.write(batch);

    std::vector<std::uint64_t> got_a;
    while (auto sample = a.take(milliseconds(got_a.size() < 2 ? 5000 : 300))) {
        got_a.push_back(sample->batch_id());
    }
    std::vector<std::uint64_t> got_b;
    while (auto sample = b.take(milliseconds(got_b.empty() ? 5000 : 300))) {
        got_b.push_back(sample->batch_id());
    }
    std::sort(got_a.begin(), got_a.end());
    EXPECT_EQ(got_a, (std::vector<std::uint64_t>{1, 2}));
    EXPECT_EQ(got_b, (std::vector<std::uint64_t>{2}));
}

TEST(DdsEndpoints, OverlongKeyIsRejectedBeforeWriting) {
    auto p = participant("endpoints_key");
    Writer<trajswarm_idl::PlanStatus> writer(p);
    trajswarm_idl::PlanStatus status;
    status.request_id(std::string(kMaxKeyLength, 'k'));
    EXPECT_NO_THROW(writer.write(status));
    status.request_id(std::string(kMaxKeyLength + 1, 'k'));
    EXPECT_THROW(writer.write(status), DdsError);
}

}  // namespace
}  // namespace trajswarm::dds
