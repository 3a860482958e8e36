#pragma once
// What the test programs that speak plain Fast DDS share (tests/hostile/hostile.cpp,
// tests/security/security_probe.cpp): the participant QoS of a profile that names its
// transports, topics created on first use, reliable keep-last endpoint QoS, a bounded clock, and
// the "--flag value" command line of a program that joins one domain with one profile.
// Templates over the PubSub type, so either copy of the wire types (the real ones, or the hostile
// program's unbounded ones) can use them.
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace raw_dds {
namespace dds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// The profile's `trajswarm_participant`, refused unless it names its transports (Fast DDS's
// builtin defaults would leave the machine).
inline dds::DomainParticipantQos participant_qos(const std::string& profile) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(profile) != ReturnCode::RETCODE_OK)
        throw std::runtime_error("cannot load profile '" + profile + "'");
    dds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile("trajswarm_participant", qos) !=
            ReturnCode::RETCODE_OK ||
        qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
        throw std::runtime_error("profile '" + profile +
                                 "' has no trajswarm_participant with explicit transports");
    return qos;
}

// The topic NAME of PubSub's type, created (and the type registered) on first use; nullptr when
// Fast DDS refuses to create it.
template <typename PubSub>
dds::Topic* find_or_create_topic(dds::DomainParticipant* participant, const std::string& name) {
    if (auto* existing = participant->find_topic(name, eprosima::fastrtps::Duration_t(0, 0)))
        return existing;
    dds::TypeSupport type(new PubSub());
    if (participant->find_type(type.get_type_name()).empty())
        type.register_type(participant);
    return participant->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
}

// Reliable, keep-last DEPTH, with DURABILITY and dynamically reserved history memory: the base of
// every writer and reader QoS of these programs (EndpointQos: DataWriterQos or DataReaderQos).
template <typename EndpointQos>
EndpointQos reliable_keep_last(dds::DurabilityQosPolicyKind durability, int32_t depth) {
    EndpointQos qos;
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind = durability;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = depth;
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    return qos;
}

// The domain, the profile and how long to act: what every such program is told.
struct ParticipantOptions {
    int domain = -1;
    std::string profile;
    double seconds = 0.0;
};

// Reads the "--flag value" pairs of argv[first..]: --domain, --profile and --seconds into
// `common`, any other flag handed to other(flag, value), which returns false for a flag it does
// not know. Throws std::invalid_argument for an unknown flag, a flag without a value, or a
// missing or out-of-range --domain (0-232) or --profile.
template <typename OtherFlag>
void read_flags(int argc, char** argv, int first, ParticipantOptions& common, OtherFlag other) {
    int i = first;
    for (; i + 1 < argc; i += 2) {
        const std::string flag = argv[i];
        const std::string value = argv[i + 1];
        if (flag == "--domain")
            common.domain = std::stoi(value);
        else if (flag == "--profile")
            common.profile = value;
        else if (flag == "--seconds")
            common.seconds = std::stod(value);
        else if (!other(flag, value))
            throw std::invalid_argument("unknown option " + flag);
    }
    if (i != argc)
        throw std::invalid_argument("option without a value");
    if (common.domain < 0 || common.domain > 232 || common.profile.empty())
        throw std::invalid_argument("--domain (0-232) and --profile are required");
}

}  // namespace raw_dds
