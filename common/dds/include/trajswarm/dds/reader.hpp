#pragma once
// Reader<T>: a DataReader (and its own Subscriber) on T's topic with T's QoS class. Fast DDS's
// listener thread only moves valid samples into a SampleQueue; the application takes them from
// its own threads (writing from inside on_data_available stalls reliable writers).
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/match_counter.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/qos.hpp"
#include "trajswarm/dds/sample_queue.hpp"
#include "trajswarm/dds/topics.hpp"

namespace trajswarm::dds {

template <typename T>
class Reader {
  public:
    using Traits = TopicTraits<T>;

    explicit Reader(
        ParticipantHandle participant,
        const eprosima::fastdds::dds::DataReaderQos& qos = reader_qos(Traits::qos_class))
        : Reader(std::move(participant), nullptr, qos) {}

    // `on_arrival` runs on Fast DDS's listener thread after new samples were queued, so that an
    // application waiting on its own condition variable can wake without a relay thread. It may
    // take() the queued samples and hand them on, but must not write to DDS or block.
    Reader(ParticipantHandle participant, std::function<void()> on_arrival,
           const eprosima::fastdds::dds::DataReaderQos& qos = reader_qos(Traits::qos_class))
        : Reader(std::move(participant), std::move(on_arrival), std::vector<std::string>{}, qos) {}

    // In the given DDS partitions (none: the default partition; "" in the list: the default
    // partition as well as the others).
    Reader(ParticipantHandle participant, std::function<void()> on_arrival,
           const std::vector<std::string>& partitions,
           const eprosima::fastdds::dds::DataReaderQos& qos = reader_qos(Traits::qos_class))
        : participant_(std::move(participant)) {
        listener_.on_arrival = std::move(on_arrival);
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

    ~Reader() {
        reader_->set_listener(nullptr);
        subscriber_->delete_datareader(reader_);
        participant_->delete_subscriber(subscriber_);
    }

    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;

    // The oldest received sample not yet taken, waiting up to `timeout`; nullopt on timeout.
    std::optional<T> take(std::chrono::milliseconds timeout) {
        return listener_.queue.pop(timeout);
    }
    // Every sample received and not yet taken, oldest first; does not wait.
    std::vector<T> take_all() { return listener_.queue.drain(); }
    std::size_t queued() const { return listener_.queue.size(); }

    bool wait_for_writers(std::size_t count, std::chrono::milliseconds timeout) const {
        return listener_.matched.wait_for(count, timeout);
    }
    std::size_t matched_writers() const { return listener_.matched.count(); }

    eprosima::fastdds::dds::DataReader& data_reader() { return *reader_; }

  private:
    struct Listener : eprosima::fastdds::dds::DataReaderListener {
        void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
            eprosima::fastdds::dds::SampleInfo info;
            T sample;
            bool queued = false;
            while (reader->take_next_sample(&sample, &info) ==
                   eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
                // Invalid samples only announce a disposed or unregistered instance.
                if (info.valid_data) {
                    queue.push(std::move(sample));
                    queued = true;
                }
                sample = T();
            }
            if (queued && on_arrival)
                on_arrival();
        }
        void on_subscription_matched(
            eprosima::fastdds::dds::DataReader*,
            const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
            matched.update(status.current_count);
        }
        SampleQueue<T> queue;
        MatchCounter matched;
        std::function<void()> on_arrival;
    };

    ParticipantHandle participant_;
    Listener listener_;
    eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
    eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace trajswarm::dds
