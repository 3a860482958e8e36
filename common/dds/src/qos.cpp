#include "trajswarm/dds/qos.hpp"

#include <algorithm>

namespace trajswarm::dds {

namespace {

using namespace eprosima::fastdds::dds;

struct HistoryShape {
    DurabilityQosPolicyKind durability;
    std::int32_t depth;      // KEEP_LAST depth per instance
    std::int32_t instances;  // 1 for unkeyed topics
};

HistoryShape shape_of(QosClass qos_class) {
    switch (qos_class) {
        case QosClass::kRequest:
        case QosClass::kLatestState:
            return {TRANSIENT_LOCAL_DURABILITY_QOS, 1, kMaxKeyedInstances};
        case QosClass::kPeriodic:
            return {VOLATILE_DURABILITY_QOS, 1, kMaxKeyedInstances};
        case QosClass::kWorkStream:
            return {VOLATILE_DURABILITY_QOS, kWorkStreamDepth, 1};
    }
    return {VOLATILE_DURABILITY_QOS, 1, 1};
}

// Shared by writers and readers. max_samples >= instances * depth, or Fast DDS refuses to create
// the endpoint; allocated_samples stays small so memory grows only with use.
template <typename Qos>
void apply_shape(Qos& qos, const HistoryShape& shape) {
    qos.reliability().kind = RELIABLE_RELIABILITY_QOS;
    qos.durability().kind = shape.durability;
    qos.history().kind = KEEP_LAST_HISTORY_QOS;
    qos.history().depth = shape.depth;
    qos.resource_limits().max_instances = shape.instances;
    qos.resource_limits().max_samples_per_instance = shape.depth;
    qos.resource_limits().max_samples = shape.instances * shape.depth;
    qos.resource_limits().allocated_samples =
        std::min<std::int32_t>(16, shape.instances * shape.depth);
}

}  // namespace

DataWriterQos writer_qos(QosClass qos_class) {
    DataWriterQos qos;
    apply_shape(qos, shape_of(qos_class));
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1, 0);
    qos.reliable_writer_qos().times.heartbeatPeriod =
        eprosima::fastrtps::Duration_t(0, kHeartbeatPeriodNanoseconds);
    if (qos_class == QosClass::kWorkStream) {
        // With Fast DDS's default of 0 the suppression timer ends at once, and re-arming it at
        // the next write wakes the writer's event thread: one more context switch per batch, in
        // every process, at every iteration. A running timer is not re-armed, so with a longer
        // window one timer covers many writes. A NACK within the window is dropped; the reader
        // repeats it after the next heartbeat (only after a loss).
        qos.reliable_writer_qos().times.nackSupressionDuration =
            eprosima::fastrtps::Duration_t(0, kWorkStreamNackSuppressionNanoseconds);
    }
    return qos;
}

DataReaderQos reader_qos(QosClass qos_class) {
    DataReaderQos qos;
    apply_shape(qos, shape_of(qos_class));
    return qos;
}

}  // namespace trajswarm::dds
