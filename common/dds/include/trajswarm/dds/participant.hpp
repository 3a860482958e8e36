#pragma once
// Creating a DomainParticipant only from an explicitly loaded, checked XML profile. Fast DDS's own
// defaults announce by multicast on every interface; nothing here ever falls back to them.
#include <cstdint>
#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "trajswarm/dds/settings.hpp"

namespace trajswarm::dds {

// Owns the participant: on release deletes every contained entity, then the participant. Writers
// and readers keep a copy, so the participant outlives them.
using ParticipantHandle = std::shared_ptr<eprosima::fastdds::dds::DomainParticipant>;

// Unicast discovery probes participant indexes [0, range); 32 leaves room for ~16 processes per
// domain plus restarts. Profiles with a smaller maxInitialPeersRange are raised to this.
constexpr std::uint32_t kMinInitialPeersRange = 32;

// Loads settings.profile_path, takes the participant profile settings.participant_profile from it,
// checks the transport policy (check_transport_policy) and raises maxInitialPeersRange to
// kMinInitialPeersRange. Creates nothing. Throws DdsError naming the file on any problem.
eprosima::fastdds::dds::DomainParticipantQos load_participant_qos(const DdsSettings& settings);

// Throws DdsError (naming `source`) unless the QoS uses no builtin transports and at least one user
// transport. Unless allow_non_loopback: with SIMPLE discovery, also unless every transport is
// shared memory or UDPv4 whitelisted to 127.x, every locator and initial peer is loopback or
// shared memory, no multicast locator is set and ROS_DISCOVERY_SERVER is unset; a LAN profile
// (the opt-in: a Discovery Server one, or SIMPLE discovery with a UDPv4 transport whitelisted to
// a LAN address and initial peers) may name non-loopback addresses, but only definite unicast
// ones (see DdsSettings::allow_non_loopback).
void check_transport_policy(const eprosima::fastdds::dds::DomainParticipantQos& qos,
                            const std::string& source, bool allow_non_loopback);

// load_participant_qos() + create the participant named `name` on settings.domain.
ParticipantHandle make_participant(const DdsSettings& settings, const std::string& name);

}  // namespace trajswarm::dds
