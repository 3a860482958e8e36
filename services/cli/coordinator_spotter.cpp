#include "coordinator_spotter.hpp"

#include <algorithm>
#include <sstream>

#include <spdlog/spdlog.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>

namespace trajswarm::cli {
namespace {

std::string prefix_of(const eprosima::fastrtps::rtps::GUID_t& guid) {
    std::ostringstream text;
    text << guid.guidPrefix;
    return text.str();
}

// False only when the identity token names a certificate subject without the coordinator role.
bool may_be_a_coordinator_certificate(const eprosima::fastrtps::rtps::ParticipantProxyData& data) {
    for (const auto& property : data.identity_token_.properties()) {
        if (property.name() == "dds.cert.sn") {
            return property.value().find("OU=coordinator") != std::string::npos;
        }
    }
    return true;
}

}  // namespace

void CoordinatorSpotter::on_participant_discovery(
    eprosima::fastdds::dds::DomainParticipant*,
    eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
        info.info.m_participantName.to_string() != kCoordinatorParticipantName) {
        return;
    }
    const std::string guid = prefix_of(info.info.m_guid);
    std::lock_guard<std::mutex> lock(mutex_);
    if (secure_ && !may_be_a_coordinator_certificate(info.info)) {
        spdlog::warn(
            "coordinator: participant {} is named '{}' but its certificate is not a "
            "coordinator's; not counted as another coordinator",
            guid, kCoordinatorParticipantName);
        return;
    }
    named_.insert(guid);
    if (!secure_ || authorized_.count(guid) > 0) {
        recognise(guid);
    }
}

void CoordinatorSpotter::onParticipantAuthentication(
    eprosima::fastdds::dds::DomainParticipant*,
    eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
    if (info.status !=
        eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
        return;
    }
    const std::string guid = prefix_of(info.guid);
    std::lock_guard<std::mutex> lock(mutex_);
    authorized_.insert(guid);
    if (named_.count(guid) > 0) {
        recognise(guid);
    }
}

void CoordinatorSpotter::recognise(const std::string& guid) {
    if (std::find(others_.begin(), others_.end(), guid) != others_.end()) {
        return;
    }
    others_.push_back(guid);
    if (serving_) {
        spdlog::warn(
            "coordinator: another coordinator (participant {}) joined this domain; it should "
            "have refused to start: both may accept the same requests",
            guid);
    }
}

std::vector<std::string> CoordinatorSpotter::others() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return others_;
}

void CoordinatorSpotter::serving() {
    std::lock_guard<std::mutex> lock(mutex_);
    serving_ = true;
}

bool is_secure_participant(const eprosima::fastdds::dds::DomainParticipant& participant) {
    const auto& properties = participant.get_qos().properties().properties();
    return std::any_of(properties.begin(), properties.end(), [](const auto& property) {
        return property.name() == "dds.sec.auth.plugin" && !property.value().empty();
    });
}

}  // namespace trajswarm::cli
