#pragma once
// QoS per class of topic. Every class is reliable; they differ in durability and history. Writers
// and readers of one topic must use the same class (TopicTraits<T>::qos_class does that).
#include <cstdint>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace trajswarm::dds {

enum class QosClass {
    // PlanRequest, CancelRequest: TRANSIENT_LOCAL, KEEP_LAST 1 per request, so a request written
    // before the coordinator is discovered (or while it restarts) still reaches it.
    kRequest,
    // PlanStatus, Problem, BestTrajectory, WorkerStatus: TRANSIENT_LOCAL, KEEP_LAST 1 per
    // instance: a late joiner gets the current value of every live instance.
    kLatestState,
    // Progress: VOLATILE, KEEP_LAST 1 per instance: only the newest report matters.
    kPeriodic,
    // CandidateBatch, EvaluationBatch: VOLATILE, deep KEEP_LAST, so a burst of batches is never
    // overwritten and a dead reader cannot block the writer (the coordinator re-sends on deadline).
    kWorkStream,
};

// Instances (requests, workers) a keyed topic may hold at once. Writers should unregister or
// dispose instances of finished requests; beyond this, writes fail with OUT_OF_RESOURCES.
constexpr std::int32_t kMaxKeyedInstances = 1024;
// Batches that may be in flight per work-stream writer or queued per reader.
constexpr std::int32_t kWorkStreamDepth = 512;
// Reliable writers announce every 50 ms (Fast DDS default: 3 s) so that losses and
// acknowledgements are handled quickly.
constexpr std::uint32_t kHeartbeatPeriodNanoseconds = 50'000'000;
// Work-stream writers ignore NACKs for up to this long after a send (Fast DDS default 0): one
// suppression timer then covers many batch writes instead of waking the event thread at each.
// Shorter than the heartbeat period, so that the two timers never expire together (a heartbeat
// due while every change is still suppressed would not be sent, delaying the first to 100 ms).
constexpr std::uint32_t kWorkStreamNackSuppressionNanoseconds = 25'000'000;

eprosima::fastdds::dds::DataWriterQos writer_qos(QosClass qos_class);
eprosima::fastdds::dds::DataReaderQos reader_qos(QosClass qos_class);

}  // namespace trajswarm::dds
