#pragma once
// The planner's topics: one per wire type (idl/trajswarm.idl), with its name and QoS class.
// docs/protocol.md says who writes and reads each.
#include <cstddef>
#include <string>

#include <trajswarm_idl/trajswarm.h>
#include <trajswarm_idl/trajswarmPubSubTypes.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "trajswarm/dds/guarded_type.hpp"
#include "trajswarm/dds/qos.hpp"

namespace trajswarm::dds {

namespace topic_name {
inline constexpr char kPlanRequest[] = "trajswarm/plan_request";
inline constexpr char kPlanStatus[] = "trajswarm/plan_status";
inline constexpr char kProblem[] = "trajswarm/problem";
inline constexpr char kCandidateBatch[] = "trajswarm/candidate_batch";
inline constexpr char kEvaluationBatch[] = "trajswarm/evaluation_batch";
inline constexpr char kProgress[] = "trajswarm/progress";
inline constexpr char kBestTrajectory[] = "trajswarm/best_trajectory";
inline constexpr char kCancelRequest[] = "trajswarm/cancel_request";
inline constexpr char kWorkerStatus[] = "trajswarm/worker_status";
}  // namespace topic_name

// Longest id (request, client, worker): the IDL's ID_MAX. Writer<T> refuses samples outside the
// IDL's bounds, and every received one outside them is dropped (GuardedType).
constexpr std::size_t kMaxKeyLength = trajswarm_idl::ID_MAX;

// The DDS partition of one worker's CandidateBatch reader: the coordinator writes each worker's
// batches in its partition, so a worker is not woken by the batches of the others. Hex-encoded,
// so that no worker id can contain a partition wildcard ('*', '?', '[').
std::string worker_partition(const std::string& worker_id);

// TopicTraits<T>: topic name, generated TopicDataType, QoS class and key (nullptr if unkeyed).
template <typename T>
struct TopicTraits;

#define TRAJSWARM_DDS_TOPIC(Type, Name, Qos, KeyExpression)                \
    template <>                                                            \
    struct TopicTraits<trajswarm_idl::Type> {                              \
        using PubSubType =                                                  \
            GuardedType<trajswarm_idl::Type##PubSubType, trajswarm_idl::Type>; \
        static constexpr const char* name = Name;                          \
        static constexpr QosClass qos_class = Qos;                         \
        static const std::string* key(const trajswarm_idl::Type& sample) { \
            (void)sample;                                                  \
            return KeyExpression;                                          \
        }                                                                  \
    }

TRAJSWARM_DDS_TOPIC(PlanRequest, topic_name::kPlanRequest, QosClass::kRequest,
                    &sample.request_id());
TRAJSWARM_DDS_TOPIC(PlanStatus, topic_name::kPlanStatus, QosClass::kLatestState,
                    &sample.request_id());
TRAJSWARM_DDS_TOPIC(Problem, topic_name::kProblem, QosClass::kLatestState, &sample.request_id());
TRAJSWARM_DDS_TOPIC(CandidateBatch, topic_name::kCandidateBatch, QosClass::kWorkStream, nullptr);
TRAJSWARM_DDS_TOPIC(EvaluationBatch, topic_name::kEvaluationBatch, QosClass::kWorkStream, nullptr);
TRAJSWARM_DDS_TOPIC(Progress, topic_name::kProgress, QosClass::kPeriodic, &sample.request_id());
TRAJSWARM_DDS_TOPIC(BestTrajectory, topic_name::kBestTrajectory, QosClass::kLatestState,
                    &sample.request_id());
TRAJSWARM_DDS_TOPIC(CancelRequest, topic_name::kCancelRequest, QosClass::kRequest,
                    &sample.request_id());
TRAJSWARM_DDS_TOPIC(WorkerStatus, topic_name::kWorkerStatus, QosClass::kLatestState,
                    &sample.worker_id());

#undef TRAJSWARM_DDS_TOPIC

// Registers `type` (if not yet registered) and returns the participant's topic `name`, creating it
// on first use. Serialised by a lock, so threads may create endpoints concurrently. Throws
// DdsError if registration or creation fails or the topic exists with another type.
eprosima::fastdds::dds::Topic* ensure_topic(eprosima::fastdds::dds::DomainParticipant& participant,
                                            const std::string& name,
                                            eprosima::fastdds::dds::TypeSupport type);

template <typename T>
eprosima::fastdds::dds::Topic* ensure_topic(
    eprosima::fastdds::dds::DomainParticipant& participant) {
    using Traits = TopicTraits<T>;
    return ensure_topic(participant, Traits::name,
                        eprosima::fastdds::dds::TypeSupport(new typename Traits::PubSubType()));
}

// Every planner topic of one participant (owned by the participant).
struct Topics {
    eprosima::fastdds::dds::Topic* plan_request = nullptr;
    eprosima::fastdds::dds::Topic* plan_status = nullptr;
    eprosima::fastdds::dds::Topic* problem = nullptr;
    eprosima::fastdds::dds::Topic* candidate_batch = nullptr;
    eprosima::fastdds::dds::Topic* evaluation_batch = nullptr;
    eprosima::fastdds::dds::Topic* progress = nullptr;
    eprosima::fastdds::dds::Topic* best_trajectory = nullptr;
    eprosima::fastdds::dds::Topic* cancel_request = nullptr;
    eprosima::fastdds::dds::Topic* worker_status = nullptr;
};

// Registers all types and creates (or finds) all topics.
Topics create_topics(eprosima::fastdds::dds::DomainParticipant& participant);

}  // namespace trajswarm::dds
