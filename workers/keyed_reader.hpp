#pragma once
// KeyedReader<T>: a DataReader on a keyed topic that reports the lifecycle of its instances, not
// only their samples. dds::Reader<T> drops the invalid samples that announce a disposed or
// writer-less instance; a worker needs them to forget a Problem, a test to see a worker dispose
// its WorkerStatus. Events go to a callback on Fast DDS's listener thread: it must only queue them
// (writing from there stalls reliable writers).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/match_counter.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/qos.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/topics.hpp"

namespace trajswarm::worker {

enum class InstanceEventKind {
    kSample,     // a new value of the instance
    kDisposed,   // a writer disposed the instance
    kNoWriters,  // every writer of the instance unregistered it or went away
};

template <typename T>
struct InstanceEvent {
    InstanceEventKind kind = InstanceEventKind::kSample;
    // The instance's key. For kDisposed/kNoWriters it is known only from an earlier sample of the
    // same instance (Fast DDS 2.9 cannot map a handle back to its key): empty if none was seen.
    std::string key;
    T sample;  // meaningful for kSample only
    dds::ParticipantId sender{};  // the participant that wrote it (kSample only)
};

template <typename T>
class KeyedReader {
  public:
    using Traits = dds::TopicTraits<T>;
    using Callback = std::function<void(InstanceEvent<T>&&)>;

    KeyedReader(
        dds::ParticipantHandle participant, Callback callback,
        const eprosima::fastdds::dds::DataReaderQos& qos = dds::reader_qos(Traits::qos_class))
        : participant_(std::move(participant)), listener_(std::move(callback)) {
        if (!participant_)
            throw dds::DdsError(std::string("KeyedReader on '") + Traits::name +
                                "': no participant");
        auto* topic = dds::ensure_topic<T>(*participant_);
        subscriber_ =
            participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
        if (subscriber_ == nullptr) {
            throw dds::DdsError(std::string("create_subscriber failed for '") + Traits::name + "'");
        }
        const auto mask = eprosima::fastdds::dds::StatusMask::data_available()
                          << eprosima::fastdds::dds::StatusMask::subscription_matched();
        reader_ = subscriber_->create_datareader(topic, qos, &listener_, mask);
        if (reader_ == nullptr) {
            participant_->delete_subscriber(subscriber_);
            throw dds::DdsError(std::string("create_datareader failed for '") + Traits::name + "'");
        }
    }

    ~KeyedReader() {
        reader_->set_listener(nullptr);
        subscriber_->delete_datareader(reader_);
        participant_->delete_subscriber(subscriber_);
    }

    KeyedReader(const KeyedReader&) = delete;
    KeyedReader& operator=(const KeyedReader&) = delete;

    bool wait_for_writers(std::size_t count, std::chrono::milliseconds timeout) const {
        return listener_.matched.wait_for(count, timeout);
    }
    std::size_t matched_writers() const { return listener_.matched.count(); }

  private:
    using HandleBytes = std::array<unsigned char, 16>;

    struct Listener : eprosima::fastdds::dds::DataReaderListener {
        explicit Listener(Callback callback) : on_event(std::move(callback)) {}

        void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
            eprosima::fastdds::dds::SampleInfo info;
            T sample;
            while (reader->take_next_sample(&sample, &info) ==
                   eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
                InstanceEvent<T> event;
                const HandleBytes handle = bytes_of(info.instance_handle);
                std::unique_lock<std::mutex> lock(keys_mutex);
                if (info.valid_data) {
                    event.kind = InstanceEventKind::kSample;
                    event.key = *Traits::key(sample);
                    keys[handle] = event.key;
                    event.sample = std::move(sample);
                    const eprosima::fastrtps::rtps::octet* writer_guid =
                        info.publication_handle.value;
                    std::copy_n(writer_guid, event.sender.size(), event.sender.begin());
                } else {
                    event.kind = info.instance_state ==
                                         eprosima::fastdds::dds::NOT_ALIVE_DISPOSED_INSTANCE_STATE
                                     ? InstanceEventKind::kDisposed
                                     : InstanceEventKind::kNoWriters;
                    const auto known = keys.find(handle);
                    if (known != keys.end())
                        event.key = known->second;
                }
                lock.unlock();
                on_event(std::move(event));
                sample = T();
            }
        }

        void on_subscription_matched(
            eprosima::fastdds::dds::DataReader*,
            const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
            matched.update(status.current_count);
        }

        static HandleBytes bytes_of(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) {
            HandleBytes out{};
            const eprosima::fastrtps::rtps::octet* value = handle.value;
            std::memcpy(out.data(), value, out.size());
            return out;
        }

        Callback on_event;
        // Fast DDS may call from several receive threads (shared memory, UDP): guard the map.
        std::mutex keys_mutex;
        std::map<HandleBytes, std::string> keys;
        dds::MatchCounter matched;
    };

    dds::ParticipantHandle participant_;
    Listener listener_;
    eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
    eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace trajswarm::worker
