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
    // The guard (check_transport_policy) always refuses builtin transports. A profile whose
    // discovery protocol is SIMPLE must then be loopback-only (127.x or shared memory, no
    // multicast) and ROS_DISCOVERY_SERVER must be unset. A Discovery Server profile (CLIENT or
    // SUPER_CLIENT with explicit servers, or SERVER/BACKUP; deploy/dds/make_lan_profile.sh) may use
    // non-loopback addresses, but only definite unicast ones: UDPv4 whitelisted to named
    // addresses, no 0.0.0.0, no multicast, no external locators. Setting this skips every check
    // but the builtin-transports one: only the tests' positive control does.
    bool allow_non_loopback = false;
};

// Highest domain id whose RTPS well-known ports (7400 + 250 * domain + ...) fit in 16 bits.
constexpr int kMaxDomainId = 232;

}  // namespace trajswarm::dds
