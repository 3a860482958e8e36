#pragma once
// ReaderEndpoint<T, Listener>: the Subscriber and DataReader of T's topic, with the listener Fast
// DDS calls for them, deleted on destruction (the listener detached first). The readers differ
// only in their listener: Reader<T> queues valid samples, KeyedReader<T> reports the lifecycle of
// instances. `Listener` is a DataReaderListener with a MatchCounter `matched` it keeps current.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/match_counter.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/qos.hpp"
#include "trajswarm/dds/topics.hpp"

namespace trajswarm::dds {

// The DDS participant (GUID prefix) that wrote a sample: who sent it, as far as DDS knows.
// Without DDS Security any participant can claim any prefix on the wire, but a participant
// using Fast DDS's own writers cannot pass itself off as another that way.
using ParticipantId = std::array<std::uint8_t, 12>;

std::string to_string(const ParticipantId& id);

// The participant of a writer's handle (its GUID: participant prefix first).
inline ParticipantId participant_of(const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
    ParticipantId id{};
    const eprosima::fastrtps::rtps::octet* guid = writer.value;
    std::copy_n(guid, id.size(), id.begin());
    return id;
}

template <typename T, typename Listener>
class ReaderEndpoint {
  public:
    using Traits = TopicTraits<T>;

    // In the given DDS partitions (none: the default partition; "" in the list: the default
    // partition as well as the others). `listener_args` construct the listener.
    template <typename... ListenerArgs>
    ReaderEndpoint(ParticipantHandle participant, const std::vector<std::string>& partitions,
                   const eprosima::fastdds::dds::DataReaderQos& qos,
                   ListenerArgs&&... listener_args)
        : participant_(std::move(participant)),
          listener_(std::forward<ListenerArgs>(listener_args)...) {
        if (!participant_)
            throw DdsError(std::string("Reader on '") + Traits::name + "': no participant");
        auto* topic = ensure_topic<T>(*participant_);
        eprosima::fastdds::dds::SubscriberQos subscriber_qos =
            eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT;
        for (const std::string& partition : partitions) {
            subscriber_qos.partition().push_back(partition.c_str());
        }
        subscriber_ = participant_->create_subscriber(subscriber_qos);
        if (subscriber_ == nullptr) {
            throw DdsError(std::string("create_subscriber failed for '") + Traits::name + "'");
        }
        const auto mask = eprosima::fastdds::dds::StatusMask::data_available()
                          << eprosima::fastdds::dds::StatusMask::subscription_matched();
        reader_ = subscriber_->create_datareader(topic, qos, &listener_, mask);
        if (reader_ == nullptr) {
            participant_->delete_subscriber(subscriber_);
            throw DdsError(std::string("create_datareader failed for '") + Traits::name +
                           "' (inconsistent QoS? max_samples must be >= max_instances * "
                           "max_samples_per_instance)");
        }
    }

    ~ReaderEndpoint() {
        reader_->set_listener(nullptr);
        subscriber_->delete_datareader(reader_);
        participant_->delete_subscriber(subscriber_);
    }

    ReaderEndpoint(const ReaderEndpoint&) = delete;
    ReaderEndpoint& operator=(const ReaderEndpoint&) = delete;

    Listener& listener() { return listener_; }
    const Listener& listener() const { return listener_; }

    bool wait_for_writers(std::size_t count, std::chrono::milliseconds timeout) const {
        return listener_.matched.wait_for(count, timeout);
    }
    std::size_t matched_writers() const { return listener_.matched.count(); }

    eprosima::fastdds::dds::DataReader& data_reader() { return *reader_; }

  private:
    ParticipantHandle participant_;
    Listener listener_;  // outlives the DataReader that calls it
    eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
    eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace trajswarm::dds
