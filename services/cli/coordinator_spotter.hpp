#pragma once
// How a starting coordinator recognises another one on its domain (one coordinator per domain:
// two would both accept every request and the workers would do the work twice).
//
// A coordinator names its participant "coordinator". On a plain profile that name is all there
// is. On a secure profile (DDS Security) names are not evidence: discovery announcements are
// seen before authentication, and anyone can take the name. There, a participant counts only
// once authenticated (PKI-DH said AUTHORIZED_PARTICIPANT) and, when its identity token names
// its certificate's subject, only if that subject has OU=coordinator (the coordinator role of
// deploy/dds/security/make_security.sh).
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

namespace trajswarm::cli {

// The participant name every coordinator takes.
constexpr char kCoordinatorParticipantName[] = "coordinator";

class CoordinatorSpotter : public eprosima::fastdds::dds::DomainParticipantListener {
  public:
    // `secure`: the own participant runs DDS Security (is_secure_participant).
    explicit CoordinatorSpotter(bool secure) : secure_(secure) {}

    void on_participant_discovery(
        eprosima::fastdds::dds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
    void onParticipantAuthentication(
        eprosima::fastdds::dds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

    // GUID prefixes of the other coordinators seen so far, in the order they were recognised.
    std::vector<std::string> others() const;
    // From now on every new one is logged as a warning (the caller serves).
    void serving();

  private:
    void recognise(const std::string& guid);  // with mutex_ held

    const bool secure_;
    mutable std::mutex mutex_;
    std::set<std::string> named_;       // discovered with the coordinator's name (and role)
    std::set<std::string> authorized_;  // authenticated (secure profiles only)
    std::vector<std::string> others_;
    bool serving_ = false;
};

// Whether the participant was created with the DDS Security authentication plugin.
bool is_secure_participant(const eprosima::fastdds::dds::DomainParticipant& participant);

}  // namespace trajswarm::cli
