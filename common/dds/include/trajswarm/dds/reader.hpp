#pragma once
// Reader<T>: a DataReader (and its own Subscriber) on T's topic with T's QoS class. Fast DDS's
// listener thread only moves valid samples into a SampleQueue; the application takes them from
// its own threads (writing from inside on_data_available stalls reliable writers).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "trajswarm/dds/match_counter.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/qos.hpp"
#include "trajswarm/dds/reader_endpoint.hpp"
#include "trajswarm/dds/sample_queue.hpp"
#include "trajswarm/dds/topics.hpp"

namespace trajswarm::dds {

// The id of a local participant, comparable with Received<T>::sender.
inline ParticipantId participant_id(const eprosima::fastdds::dds::DomainParticipant& participant) {
    ParticipantId id{};
    const auto& prefix = participant.guid().guidPrefix.value;
    std::copy_n(prefix, id.size(), id.begin());
    return id;
}

// A remote writer of the topic matched or unmatched (it left, or its participant did: after the
// participant's lease when it died), with the participant it belongs to.
struct WriterMatchEvent {
    ParticipantId participant{};
    bool matched = false;
};

// A sample and the participant whose writer sent it.
template <typename T>
struct Received {
    T sample;
    ParticipantId sender{};
};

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
        : endpoint_(std::move(participant), partitions, qos, std::move(on_arrival)) {}

    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;

    // The oldest received sample not yet taken, waiting up to `timeout`; nullopt on timeout.
    std::optional<T> take(std::chrono::milliseconds timeout) {
        auto received = endpoint_.listener().queue.pop(timeout);
        if (!received)
            return std::nullopt;
        return std::move(received->sample);
    }
    // Every sample received and not yet taken, oldest first; does not wait.
    std::vector<T> take_all() {
        std::vector<T> samples;
        for (auto& received : endpoint_.listener().queue.drain())
            samples.push_back(std::move(received.sample));
        return samples;
    }
    // The same, with the participant that sent each sample.
    std::optional<Received<T>> take_received(std::chrono::milliseconds timeout) {
        return endpoint_.listener().queue.pop(timeout);
    }
    std::vector<Received<T>> take_all_received() { return endpoint_.listener().queue.drain(); }
    std::size_t queued() const { return endpoint_.listener().queue.size(); }

    bool wait_for_writers(std::size_t count, std::chrono::milliseconds timeout) const {
        return endpoint_.wait_for_writers(count, timeout);
    }
    std::size_t matched_writers() const { return endpoint_.matched_writers(); }
    // From now on, keep the writers matched and unmatched for take_writer_events() (off by
    // default: a reader whose owner never takes them would keep every one).
    void track_writers() { endpoint_.listener().track_writers.store(true); }
    // Writers matched and unmatched since the last call, in the order seen; does not wait.
    std::vector<WriterMatchEvent> take_writer_events() {
        return endpoint_.listener().writer_events.drain();
    }

    eprosima::fastdds::dds::DataReader& data_reader() { return endpoint_.data_reader(); }

  private:
    struct Listener : eprosima::fastdds::dds::DataReaderListener {
        explicit Listener(std::function<void()> arrival) : on_arrival(std::move(arrival)) {}

        void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
            eprosima::fastdds::dds::SampleInfo info;
            Received<T> received;
            bool queued = false;
            while (reader->take_next_sample(&received.sample, &info) ==
                   eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
                // Invalid samples only announce a disposed or unregistered instance.
                if (info.valid_data) {
                    received.sender = participant_of(info.publication_handle);
                    queue.push(std::move(received));
                    queued = true;
                }
                received = Received<T>();
            }
            if (queued && on_arrival)
                on_arrival();
        }
        void on_subscription_matched(
            eprosima::fastdds::dds::DataReader*,
            const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
            matched.update(status.current_count);
            if (status.current_count_change != 0 && track_writers.load()) {
                WriterMatchEvent event;
                event.matched = status.current_count_change > 0;
                event.participant = participant_of(status.last_publication_handle);
                writer_events.push(event);
            }
        }
        SampleQueue<Received<T>> queue;
        SampleQueue<WriterMatchEvent> writer_events;
        std::atomic<bool> track_writers{false};
        MatchCounter matched;
        std::function<void()> on_arrival;
    };

    ReaderEndpoint<T, Listener> endpoint_;
};

}  // namespace trajswarm::dds
