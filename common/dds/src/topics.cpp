#include "trajswarm/dds/topics.hpp"

#include <mutex>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/reader.hpp"

namespace trajswarm::dds {

namespace {
using eprosima::fastdds::dds::DomainParticipant;
using eprosima::fastdds::dds::Topic;
using eprosima::fastdds::dds::TypeSupport;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

// Find-or-create is not atomic in Fast DDS; one lock for all participants is plenty (creation is
// rare and fast).
std::mutex& creation_mutex() {
    static std::mutex mutex;
    return mutex;
}
}  // namespace

std::string to_string(const ParticipantId& id) {
    static const char kHex[] = "0123456789abcdef";
    std::string text;
    for (std::size_t i = 0; i < id.size(); ++i) {
        if (i > 0 && i % 4 == 0)
            text += '.';
        text += kHex[id[i] >> 4];
        text += kHex[id[i] & 0xf];
    }
    return text;
}

std::string worker_partition(const std::string& worker_id) {
    static const char kHex[] = "0123456789abcdef";
    std::string partition = "trajswarm.worker.";
    for (const char c : worker_id) {
        const auto byte = static_cast<unsigned char>(c);
        partition += kHex[byte >> 4];
        partition += kHex[byte & 0xf];
    }
    return partition;
}

Topic* ensure_topic(DomainParticipant& participant, const std::string& name, TypeSupport type) {
    std::lock_guard<std::mutex> lock(creation_mutex());
    const std::string type_name = type.get_type_name();
    if (participant.find_type(type_name).empty() &&
        type.register_type(&participant) != ReturnCode::RETCODE_OK) {
        throw DdsError("register_type failed for '" + type_name + "'");
    }
    if (auto* existing = participant.lookup_topicdescription(name)) {
        auto* topic = dynamic_cast<Topic*>(existing);
        if (topic == nullptr || existing->get_type_name() != type_name) {
            throw DdsError("topic '" + name + "' already exists with type '" +
                           existing->get_type_name() + "', not '" + type_name + "'");
        }
        return topic;
    }
    Topic* topic =
        participant.create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr)
        throw DdsError("create_topic failed for '" + name + "'");
    return topic;
}

Topics create_topics(DomainParticipant& participant) {
    Topics topics;
    topics.plan_request = ensure_topic<trajswarm_idl::PlanRequest>(participant);
    topics.plan_status = ensure_topic<trajswarm_idl::PlanStatus>(participant);
    topics.problem = ensure_topic<trajswarm_idl::Problem>(participant);
    topics.candidate_batch = ensure_topic<trajswarm_idl::CandidateBatch>(participant);
    topics.evaluation_batch = ensure_topic<trajswarm_idl::EvaluationBatch>(participant);
    topics.progress = ensure_topic<trajswarm_idl::Progress>(participant);
    topics.best_trajectory = ensure_topic<trajswarm_idl::BestTrajectory>(participant);
    topics.cancel_request = ensure_topic<trajswarm_idl::CancelRequest>(participant);
    topics.worker_status = ensure_topic<trajswarm_idl::WorkerStatus>(participant);
    return topics;
}

}  // namespace trajswarm::dds
