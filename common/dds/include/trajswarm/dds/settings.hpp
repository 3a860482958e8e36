#pragma once
// Where a process joins the DDS data space: domain id and the XML profile that defines transports.
#include <string>

namespace trajswarm::dds {

// Default Fast DDS profile: $TRAJSWARM_DDS_PROFILE if set and not empty, else the shipped
// <deploy>/dds/loopback.xml (shared memory + UDPv4 on 127.0.0.1 only).
std::string default_profile_path();

struct DdsSettings {
    int domain = 0;  // the --domain option of the programs; each test uses its own
    std::string profile_path = default_profile_path();
    std::string participant_profile = "trajswarm_participant";  // profile_name inside the file
    // The guard refuses any transport, locator or peer that is not loopback or shared memory.
    // Only a deliberate LAN deployment (e.g. a Discovery Server profile) sets this.
    bool allow_non_loopback = false;
};

// Highest domain id whose RTPS well-known ports (7400 + 250 * domain + ...) fit in 16 bits.
constexpr int kMaxDomainId = 232;

}  // namespace trajswarm::dds
