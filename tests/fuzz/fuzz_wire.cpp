// The decoding of every wire type as a receiving process runs it: the first byte chooses the type
// (of the nine in idl/trajswarm.idl), the rest is the serialised payload (CDR encapsulation
// header included) handed to the type's TopicDataType, the generated one wrapped in GuardedType
// (deserialize, then the IDL's bounds), then getKey as Fast DDS calls it for a keyed topic, and a
// re-serialisation of what was accepted. Any outcome but accepted or refused is a finding.
#include <cstring>
#include <memory>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <spdlog/spdlog.h>

#include "fuzz_target.hpp"
#include "trajswarm/dds/topics.hpp"

namespace {

template <typename T>
void decode(const std::uint8_t* data, std::size_t size) {
    using PubSubType = typename trajswarm::dds::TopicTraits<T>::PubSubType;
    static PubSubType type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
    if (size > 0)
        std::memcpy(payload.data, data, size);
    payload.length = static_cast<std::uint32_t>(size);
    T sample;
    if (!type.deserialize(&payload, &sample))
        return;
    eprosima::fastrtps::rtps::InstanceHandle_t handle;
    type.getKey(&sample, &handle, false);
    type.getKey(&sample, &handle, true);
    eprosima::fastrtps::rtps::SerializedPayload_t again(type.getSerializedSizeProvider(&sample)());
    type.serialize(&sample, &again);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = [] {
        spdlog::set_level(spdlog::level::off);  // every refusal is logged otherwise
        return true;
    }();
    (void)quiet;
    if (size == 0)
        return 0;
    const std::uint8_t which = data[0] % 9;
    ++data;
    --size;
    switch (which) {
        case 0:
            decode<trajswarm_idl::PlanRequest>(data, size);
            break;
        case 1:
            decode<trajswarm_idl::PlanStatus>(data, size);
            break;
        case 2:
            decode<trajswarm_idl::Problem>(data, size);
            break;
        case 3:
            decode<trajswarm_idl::CandidateBatch>(data, size);
            break;
        case 4:
            decode<trajswarm_idl::EvaluationBatch>(data, size);
            break;
        case 5:
            decode<trajswarm_idl::Progress>(data, size);
            break;
        case 6:
            decode<trajswarm_idl::BestTrajectory>(data, size);
            break;
        case 7:
            decode<trajswarm_idl::CancelRequest>(data, size);
            break;
        default:
            decode<trajswarm_idl::WorkerStatus>(data, size);
            break;
    }
    return 0;
}
