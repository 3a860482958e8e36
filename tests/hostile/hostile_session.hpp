#pragma once
// The hostile program's DDS plumbing (tests/hostile/hostile.cpp): one participant on a loopback
// profile, writers and readers with the QoS an attacker picks, and small helpers. Plain Fast DDS
// over the hostile (unbounded) copy of the wire types.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace hostile {
namespace dds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

std::string read_file(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw std::runtime_error("cannot read '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

template <typename T>
T* not_null(T* p, const char* what) {
    if (p == nullptr)
        throw std::runtime_error(std::string(what) + " failed");
    return p;
}

// Reliable, transient-local, keep-last-1, no instance limit: what the attacker chooses.
dds::DataWriterQos writer_qos(bool durable) {
    dds::DataWriterQos qos;
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind =
        durable ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = durable ? 1 : 64;
    qos.resource_limits().max_instances = 100000;
    qos.resource_limits().max_samples_per_instance = durable ? 1 : 64;
    qos.resource_limits().max_samples = 100000 * (durable ? 1 : 64);
    qos.resource_limits().allocated_samples = 16;
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50000000);
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    return qos;
}

dds::DataReaderQos reader_qos(bool durable) {
    dds::DataReaderQos qos;
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind =
        durable ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = durable ? 1 : 512;
    qos.resource_limits().max_instances = 100000;
    qos.resource_limits().max_samples_per_instance = durable ? 1 : 512;
    qos.resource_limits().max_samples = 100000 * (durable ? 1 : 512);
    qos.resource_limits().allocated_samples = 16;
    // Not DYNAMIC_RESERVE_MEMORY_MODE: a reader in that mode (Fast DDS 2.9.1) stopped receiving
    // after about 290 PlanStatus samples, measured with the flood attack.
    return qos;
}

class Session {
  public:
    Session(int domain, const std::string& profile) {
        auto* factory = dds::DomainParticipantFactory::get_instance();
        if (factory->load_XML_profiles_file(profile) != ReturnCode::RETCODE_OK)
            throw std::runtime_error("cannot load profile '" + profile + "'");
        dds::DomainParticipantQos qos;
        if (factory->get_participant_qos_from_profile("trajswarm_participant", qos) !=
                ReturnCode::RETCODE_OK ||
            qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
            throw std::runtime_error("profile '" + profile + "' is not a loopback profile");
        qos.name("hostile");
        participant_ = not_null(factory->create_participant(domain, qos), "create_participant");
    }
    ~Session() {
        participant_->delete_contained_entities();
        dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }

    template <typename PubSub>
    dds::Topic* topic(const std::string& name) {
        if (auto* existing = participant_->find_topic(name, eprosima::fastrtps::Duration_t(0, 0)))
            return existing;
        dds::TypeSupport type(new PubSub());
        if (participant_->find_type(type.get_type_name()).empty())
            type.register_type(participant_);
        return not_null(
            participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT),
            "create_topic");
    }

    template <typename PubSub>
    dds::DataWriter* writer(const std::string& name, bool durable) {
        auto* publisher = not_null(participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT),
                                   "create_publisher");
        return not_null(publisher->create_datawriter(topic<PubSub>(name), writer_qos(durable)),
                        "create_datawriter");
    }

    template <typename PubSub>
    dds::DataReader* reader(const std::string& name, bool durable,
                            const std::vector<std::string>& partitions = {}) {
        dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
        for (const auto& p : partitions)
            sq.partition().push_back(p.c_str());
        auto* subscriber = not_null(participant_->create_subscriber(sq), "create_subscriber");
        return not_null(subscriber->create_datareader(topic<PubSub>(name), reader_qos(durable)),
                        "create_datareader");
    }

  private:
    dds::DomainParticipant* participant_ = nullptr;
};

template <typename T>
std::vector<T> take_all(dds::DataReader* reader) {
    std::vector<T> out;
    T sample;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode::RETCODE_OK) {
        if (info.valid_data)
            out.push_back(sample);
        sample = T();
    }
    return out;
}

// Waits (up to 10 s) until the reader is matched with at least one writer (the coordinator's).
void wait_matched(dds::DataReader* reader) {
    const auto start = Clock::now();
    dds::SubscriptionMatchedStatus status;
    while (std::chrono::duration<double>(Clock::now() - start).count() < 10.0) {
        reader->get_subscription_matched_status(status);
        if (status.current_count > 0)
            return;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

bool timed_out(Clock::time_point start, double seconds) {
    return std::chrono::duration<double>(Clock::now() - start).count() > seconds;
}

}  // namespace hostile
