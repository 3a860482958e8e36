#pragma once
// KeyedReader<T>: a DataReader on a keyed topic that reports the lifecycle of its instances, not
// only their samples. Reader<T> drops the invalid samples that announce a disposed or
// writer-less instance; a worker needs them to forget a Problem, a test to see a worker dispose
// its WorkerStatus. Events go to a callback on Fast DDS's listener thread: it must only queue them
// (writing from there stalls reliable writers). The endpoint itself is Reader<T>'s.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "trajswarm/dds/match_counter.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/qos.hpp"
#include "trajswarm/dds/reader_endpoint.hpp"
#include "trajswarm/dds/topics.hpp"

namespace trajswarm::dds {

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
    T sample;                // meaningful for kSample only
    ParticipantId sender{};  // the participant that wrote it (kSample only)
};

template <typename T>
class KeyedReader {
  public:
    using Callback = std::function<void(InstanceEvent<T>&&)>;

    KeyedReader(
        ParticipantHandle participant, Callback callback,
        const eprosima::fastdds::dds::DataReaderQos& qos = reader_qos(TopicTraits<T>::qos_class))
        : endpoint_(std::move(participant), std::vector<std::string>{}, qos, std::move(callback)) {}

    KeyedReader(const KeyedReader&) = delete;
    KeyedReader& operator=(const KeyedReader&) = delete;

    bool wait_for_writers(std::size_t count, std::chrono::milliseconds timeout) const {
        return endpoint_.wait_for_writers(count, timeout);
    }
    std::size_t matched_writers() const { return endpoint_.matched_writers(); }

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
                    event.key = *TopicTraits<T>::key(sample);
                    keys[handle] = event.key;
                    event.sample = std::move(sample);
                    event.sender = participant_of(info.publication_handle);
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
        MatchCounter matched;
    };

    ReaderEndpoint<T, Listener> endpoint_;
};

}  // namespace trajswarm::dds
