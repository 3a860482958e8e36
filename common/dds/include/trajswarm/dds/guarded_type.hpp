#pragma once
// GuardedType<PubSubType, T>: the generated TopicDataType of T, made safe against whatever a
// participant sends. Fast DDS calls deserialize() and getKey() on its own threads, where an
// exception (a key longer than the generated key buffer, a malformed payload) aborts the process:
// here every exception becomes "this sample is invalid", and a sample outside the IDL's bounds
// (wire_bounds.hpp) is refused in deserialize(), so Fast DDS drops it before any reader sees it.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <spdlog/spdlog.h>

#include "trajswarm/dds/wire_bounds.hpp"

namespace trajswarm::dds {

// Samples refused by any GuardedType in this process (malformed, out of bounds, unhashable key).
std::uint64_t refused_samples();
// Counts one refusal and logs it (the first ten, then every 1000th: a flood must not flood logs).
void note_refused_sample(const std::string& type_name, const std::string& why);

template <typename Generated, typename T>
class GuardedType : public Generated {
  public:
    bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
        try {
            return Generated::serialize(data, payload);
        } catch (const std::exception&) {
            return false;
        }
    }

    bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload,
                     void* data) override {
        try {
            if (!Generated::deserialize(payload, data)) {
                note_refused_sample(this->getName(), "malformed payload");
                return false;
            }
        } catch (const std::exception& e) {
            note_refused_sample(this->getName(), std::string("malformed payload: ") + e.what());
            return false;
        }
        const std::string violation = bound_violation(*static_cast<const T*>(data));
        if (!violation.empty()) {
            note_refused_sample(this->getName(), violation);
            return false;
        }
        return true;
    }

    // Never fails: Fast DDS asserts that every received change has an instance (an unhashable key
    // made DataReaderHistory abort). A sample outside the bounds (or whose key cannot be hashed)
    // gets the one poison instance, so a flood of them holds one history slot; deserialize()
    // then refuses it, so no reader ever sees it.
    bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
                bool force_md5) override {
        if (bound_violation(*static_cast<const T*>(data)).empty()) {
            try {
                return Generated::getKey(data, handle, force_md5);
            } catch (const std::exception&) {
                note_refused_sample(this->getName(), "key too long to hash");
            }
        }
        for (std::size_t i = 0; i < 16; ++i) {
            handle->value[i] = 0xff;
        }
        return true;
    }
};

}  // namespace trajswarm::dds
