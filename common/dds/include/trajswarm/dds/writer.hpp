#pragma once
// Writer<T>: a DataWriter (and its own Publisher) on T's topic with T's QoS class, deleted on
// destruction. Thread safe: Fast DDS serialises writes internally.
#include <chrono>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/match_counter.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/qos.hpp"
#include "trajswarm/dds/topics.hpp"
#include "trajswarm/dds/wire_bounds.hpp"

namespace trajswarm::dds {

template <typename T>
class Writer {
  public:
    using Traits = TopicTraits<T>;

    explicit Writer(
        ParticipantHandle participant,
        const eprosima::fastdds::dds::DataWriterQos& qos = writer_qos(Traits::qos_class))
        : Writer(std::move(participant), std::vector<std::string>{}, qos) {}

    // In the given DDS partitions (none: the default partition): it only matches readers whose
    // subscriber shares one of them (see worker_partition()).
    Writer(ParticipantHandle participant, const std::vector<std::string>& partitions,
           const eprosima::fastdds::dds::DataWriterQos& qos = writer_qos(Traits::qos_class))
        : participant_(std::move(participant)) {
        if (!participant_)
            throw DdsError(std::string("Writer on '") + Traits::name + "': no participant");
        auto* topic = ensure_topic<T>(*participant_);
        eprosima::fastdds::dds::PublisherQos publisher_qos =
            eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT;
        for (const std::string& partition : partitions) {
            publisher_qos.partition().push_back(partition.c_str());
        }
        publisher_ = participant_->create_publisher(publisher_qos);
        if (publisher_ == nullptr) {
            throw DdsError(std::string("create_publisher failed for '") + Traits::name + "'");
        }
        writer_ = publisher_->create_datawriter(
            topic, qos, &listener_, eprosima::fastdds::dds::StatusMask::publication_matched());
        if (writer_ == nullptr) {
            participant_->delete_publisher(publisher_);
            throw DdsError(std::string("create_datawriter failed for '") + Traits::name +
                           "' (inconsistent QoS? max_samples must be >= max_instances * "
                           "max_samples_per_instance)");
        }
    }

    ~Writer() {
        writer_->set_listener(nullptr);
        publisher_->delete_datawriter(writer_);
        participant_->delete_publisher(publisher_);
    }

    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;

    // Publishes one sample. Throws DdsError if it is outside the IDL's bounds or Fast DDS refuses
    // it (e.g. a full history of unacknowledged samples for longer than max_blocking_time).
    void write(const T& sample) {
        check_key(sample);
        const auto code =
            writer_->write(const_cast<T*>(&sample), eprosima::fastdds::dds::HANDLE_NIL);
        if (code != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
            throw DdsError(std::string("write on '") + Traits::name + "' failed (return code " +
                           std::to_string(code()) + ")");
        }
    }

    // Keyed topics: marks the sample's instance as gone, so late joiners no longer receive it.
    void dispose(const T& sample) {
        check_key(sample);
        const auto code =
            writer_->dispose(const_cast<T*>(&sample), eprosima::fastdds::dds::HANDLE_NIL);
        if (code != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
            throw DdsError(std::string("dispose on '") + Traits::name + "' failed (return code " +
                           std::to_string(code()) + ")");
        }
    }

    // Keyed topics: disposes and unregisters the sample's instance, so that the writer forgets it
    // once its readers acknowledged (a disposed-only instance keeps its slot, and a full writer
    // refuses every new instance with return code 10).
    void retire(const T& sample) {
        check_key(sample);
        const auto code = writer_->unregister_instance(const_cast<T*>(&sample),
                                                       eprosima::fastdds::dds::HANDLE_NIL);
        if (code != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
            throw DdsError(std::string("unregister on '") + Traits::name +
                           "' failed (return code " + std::to_string(code()) + ")");
        }
    }

    // Keyed topics: true once every matched reader acknowledged the samples of `sample`'s
    // instance (at once, without waiting). Retiring an instance before that can evict a sample
    // a slow reader has not had: the unregister takes the instance's only KEEP_LAST slot.
    bool acknowledged(const T& sample) {
        const auto code = writer_->wait_for_acknowledgments(const_cast<T*>(&sample),
                                                            eprosima::fastdds::dds::HANDLE_NIL,
                                                            eprosima::fastrtps::Duration_t(0, 0));
        // PRECONDITION_NOT_MET: the writer does not know the instance (nothing left to lose).
        return code == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK ||
               code == eprosima::fastrtps::types::ReturnCode_t::RETCODE_PRECONDITION_NOT_MET;
    }

    // True once `count` readers are matched. Write to VOLATILE topics only after this.
    bool wait_for_readers(std::size_t count, std::chrono::milliseconds timeout) const {
        return listener_.matched.wait_for(count, timeout);
    }
    std::size_t matched_readers() const { return listener_.matched.count(); }

    // True once every matched reader acknowledged every sample written so far. Call before a
    // process exits, or its last samples may never leave.
    bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
        const auto seconds = std::chrono::duration<double>(timeout).count();
        return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(seconds)) ==
               eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
    }

    eprosima::fastdds::dds::DataWriter& data_writer() { return *writer_; }

  private:
    struct Listener : eprosima::fastdds::dds::DataWriterListener {
        void on_publication_matched(
            eprosima::fastdds::dds::DataWriter*,
            const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
            matched.update(status.current_count);
        }
        MatchCounter matched;
    };

    // Every reader drops a sample outside the IDL's bounds: refuse to send it at all.
    static void check_key(const T& sample) {
        const std::string violation = bound_violation(sample);
        if (!violation.empty()) {
            throw DdsError(std::string("a '") + Traits::name +
                           "' sample outside the wire bounds: " + violation);
        }
    }

    ParticipantHandle participant_;
    Listener listener_;
    eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
    eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace trajswarm::dds
