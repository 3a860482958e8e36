#include "trajswarm/dds/participant.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>

#include <sys/stat.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv6TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "trajswarm/dds/dds_error.hpp"

namespace trajswarm::dds {

namespace {

using eprosima::fastdds::dds::DomainParticipant;
using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastdds::dds::DomainParticipantQos;
using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::TransportDescriptorInterface;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastdds::rtps::UDPv6TransportDescriptor;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::rtps::LocatorList_t;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

bool is_loopback_ipv4(const std::string& address) {
    return address.rfind("127.", 0) == 0;
}

bool is_loopback_locator(const Locator_t& locator) {
    if (locator.kind == LOCATOR_KIND_SHM)
        return true;
    return locator.kind == LOCATOR_KIND_UDPv4 && is_loopback_ipv4(IPLocator::toIPv4string(locator));
}

std::string describe(const Locator_t& locator) {
    std::ostringstream out;
    out << locator;
    return out.str();
}

void require_loopback(const LocatorList_t& locators, const std::string& what,
                      const std::string& source) {
    for (const Locator_t& locator : locators) {
        if (!is_loopback_locator(locator)) {
            throw DdsError(source + ": " + what + " contains " + describe(locator) +
                           ", which is not 127.x or shared memory (loopback-only policy)");
        }
    }
}

void require_empty(const LocatorList_t& locators, const std::string& what,
                   const std::string& source) {
    if (!locators.empty()) {
        throw DdsError(source + ": " + what +
                       " must be empty under the loopback-only policy, has " +
                       describe(*locators.begin()));
    }
}

void check_loopback_transport(const TransportDescriptorInterface& descriptor, std::size_t index,
                              const std::string& source) {
    const std::string which = source + ": user transport #" + std::to_string(index);
    if (dynamic_cast<const SharedMemTransportDescriptor*>(&descriptor) != nullptr)
        return;
    const auto* udp = dynamic_cast<const UDPv4TransportDescriptor*>(&descriptor);
    if (udp == nullptr) {
        throw DdsError(which + " is neither SHM nor UDPv4; only those are allowed on loopback");
    }
    if (udp->interfaceWhiteList.empty()) {
        throw DdsError(which +
                       " (UDPv4) has no interfaceWhiteList; without one it binds and multicasts on "
                       "every interface. Whitelist 127.0.0.1");
    }
    for (const std::string& address : udp->interfaceWhiteList) {
        if (!is_loopback_ipv4(address)) {
            throw DdsError(which + " (UDPv4) whitelists '" + address +
                           "', which is not a 127.x address");
        }
    }
}

// One definite unicast IPv4 address: not 0.0.0.0 (every interface), not multicast, not broadcast.
bool is_specific_unicast_ipv4(const std::string& address) {
    if (!IPLocator::isIPv4(address))
        return false;
    Locator_t locator(LOCATOR_KIND_UDPv4, 0);
    if (!IPLocator::setIPv4(locator, address))
        return false;
    return !IPLocator::isAny(locator) && !IPLocator::isMulticast(locator) &&
           address != "255.255.255.255";
}

bool is_specific_unicast_locator(const Locator_t& locator) {
    if (locator.kind == LOCATOR_KIND_SHM)
        return true;
    return locator.kind == LOCATOR_KIND_UDPv4 &&
           is_specific_unicast_ipv4(IPLocator::toIPv4string(locator));
}

void require_unicast(const LocatorList_t& locators, const std::string& what,
                     const std::string& source) {
    for (const Locator_t& locator : locators) {
        if (!is_specific_unicast_locator(locator)) {
            throw DdsError(source + ": " + what + " contains " + describe(locator) +
                           ", which is not one definite unicast UDPv4 address or shared memory "
                           "(Discovery Server policy: no multicast, no 0.0.0.0)");
        }
    }
}

// A deliberate LAN deployment names where discovery happens: the participant is a Discovery
// Server client with explicit servers, or a server itself (its listening locators are checked
// like every other locator).
bool uses_explicit_discovery_servers(const DomainParticipantQos& qos) {
    const auto& discovery = qos.wire_protocol().builtin.discovery_config;
    switch (discovery.discoveryProtocol) {
        case DiscoveryProtocol_t::CLIENT:
        case DiscoveryProtocol_t::SUPER_CLIENT:
            return !discovery.m_DiscoveryServers.empty();
        case DiscoveryProtocol_t::SERVER:
        case DiscoveryProtocol_t::BACKUP:
            return true;
        default:
            return false;
    }
}

void check_discovery_server_transport(const TransportDescriptorInterface& descriptor,
                                      std::size_t index, const std::string& source) {
    const std::string which = source + ": user transport #" + std::to_string(index);
    if (dynamic_cast<const SharedMemTransportDescriptor*>(&descriptor) != nullptr)
        return;
    const auto* udp = dynamic_cast<const UDPv4TransportDescriptor*>(&descriptor);
    if (udp == nullptr) {
        throw DdsError(which + " is neither SHM nor UDPv4; only those are allowed");
    }
    if (udp->interfaceWhiteList.empty()) {
        throw DdsError(which +
                       " (UDPv4) has no interfaceWhiteList; without one it binds and sends on "
                       "every interface. Whitelist this host's LAN address");
    }
    for (const std::string& address : udp->interfaceWhiteList) {
        if (!is_specific_unicast_ipv4(address)) {
            throw DdsError(which + " (UDPv4) whitelists '" + address +
                           "', which is not one definite unicast IPv4 address");
        }
    }
}

// The other LAN opt-in: SIMPLE discovery sent only to named peers (make_lan_profile.sh --peers),
// recognised by a UDPv4 transport whitelisted to an address that is not loopback. What DDS
// Security across hosts needs with Fast DDS 2.9, whose Discovery Server cannot carry secure
// endpoint discovery.
bool uses_explicit_lan_peers(const DomainParticipantQos& qos) {
    if (qos.wire_protocol().builtin.discovery_config.discoveryProtocol !=
        DiscoveryProtocol_t::SIMPLE)
        return false;
    for (const auto& descriptor : qos.transport().user_transports) {
        const auto* udp = dynamic_cast<const UDPv4TransportDescriptor*>(descriptor.get());
        if (udp == nullptr)
            continue;
        for (const std::string& address : udp->interfaceWhiteList) {
            if (!is_loopback_ipv4(address))
                return true;
        }
    }
    return false;
}

// The LAN policy (a Discovery Server, or named peers): unicast only, to and from explicitly
// named addresses.
void check_discovery_server_policy(const DomainParticipantQos& qos, const std::string& source) {
    const auto& transport = qos.transport();
    for (std::size_t i = 0; i < transport.user_transports.size(); ++i) {
        check_discovery_server_transport(*transport.user_transports[i], i, source);
    }
    const auto& wire = qos.wire_protocol();
    const auto& builtin = wire.builtin;
    if (builtin.metatrafficUnicastLocatorList.empty()) {
        throw DdsError(
            source +
            ": metatrafficUnicastLocatorList is empty; Fast DDS would then add multicast "
            "discovery locators. Set this host's LAN address");
    }
    require_unicast(builtin.metatrafficUnicastLocatorList, "metatrafficUnicastLocatorList", source);
    require_unicast(builtin.initialPeersList, "initialPeersList", source);
    require_unicast(wire.default_unicast_locator_list, "defaultUnicastLocatorList", source);
    require_empty(builtin.metatrafficMulticastLocatorList, "metatrafficMulticastLocatorList",
                  source);
    require_empty(wire.default_multicast_locator_list, "defaultMulticastLocatorList", source);
    for (const auto& server : builtin.discovery_config.m_DiscoveryServers) {
        if (server.metatrafficUnicastLocatorList.empty()) {
            throw DdsError(source + ": a discovery server has no metatrafficUnicastLocatorList");
        }
        require_unicast(server.metatrafficUnicastLocatorList, "a discovery server's locators",
                        source);
        require_empty(server.metatrafficMulticastLocatorList,
                      "a discovery server's multicast locators", source);
    }
    if (!builtin.metatraffic_external_unicast_locators.empty() ||
        !wire.default_external_unicast_locators.empty()) {
        throw DdsError(source + ": external locators are not allowed");
    }
}

// Whether an interface that is up carries this IPv4 address (in this network namespace).
bool is_configured_here(const std::string& address) {
    in_addr wanted{};
    if (inet_pton(AF_INET, address.c_str(), &wanted) != 1)
        return false;
    ifaddrs* interfaces = nullptr;
    if (getifaddrs(&interfaces) != 0)
        return false;
    bool found = false;
    for (const ifaddrs* i = interfaces; i != nullptr && !found; i = i->ifa_next) {
        if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET || !(i->ifa_flags & IFF_UP))
            continue;
        found = reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr.s_addr == wanted.s_addr;
    }
    freeifaddrs(interfaces);
    return found;
}

// Fast DDS only logs when no whitelisted address exists ("All whitelist interfaces were filtered
// out") and then runs without any working transport, for ever. Fail instead, so that the caller
// (or systemd's Restart=) can retry once the network is up.
void require_whitelisted_addresses_here(const DomainParticipantQos& qos,
                                        const std::string& source) {
    for (const auto& descriptor : qos.transport().user_transports) {
        const auto* udp = dynamic_cast<const UDPv4TransportDescriptor*>(descriptor.get());
        if (udp == nullptr)
            continue;
        for (const std::string& address : udp->interfaceWhiteList) {
            if (!is_loopback_ipv4(address) && !is_configured_here(address)) {
                throw DdsError(source + ": the UDPv4 transport whitelists " + address +
                               ", which no interface that is up has on this host");
            }
        }
    }
}

// The descriptors in a profile's QoS are shared with Fast DDS's profile cache: replace, never edit.
template <typename Descriptor>
bool raise_peers_range(std::shared_ptr<TransportDescriptorInterface>& descriptor) {
    auto typed = std::dynamic_pointer_cast<Descriptor>(descriptor);
    if (!typed)
        return false;
    auto copy = std::make_shared<Descriptor>(*typed);
    copy->maxInitialPeersRange = kMinInitialPeersRange;
    descriptor = copy;
    return true;
}

void raise_initial_peers_range(DomainParticipantQos& qos, const std::string& source) {
    for (auto& descriptor : qos.transport().user_transports) {
        if (descriptor->max_initial_peers_range() >= kMinInitialPeersRange)
            continue;
        if (!raise_peers_range<UDPv4TransportDescriptor>(descriptor) &&
            !raise_peers_range<UDPv6TransportDescriptor>(descriptor) &&
            !raise_peers_range<SharedMemTransportDescriptor>(descriptor)) {
            spdlog::warn("{}: cannot raise maxInitialPeersRange of a transport of unknown kind",
                         source);
        }
    }
}

bool file_is_readable(const std::string& path) {
    return std::ifstream(path).good();
}

// Fast DDS resolves profile names across every file loaded in the process; make sure the one we
// take really is defined in the requested file (catches a renamed or misspelt profile).
bool file_mentions_profile(const std::string& path, const std::string& profile) {
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return text.find("profile_name=\"" + profile + "\"") != std::string::npos ||
           text.find("profile_name='" + profile + "'") != std::string::npos;
}

}  // namespace

void check_transport_policy(const DomainParticipantQos& qos, const std::string& source,
                            bool allow_non_loopback) {
    const auto& transport = qos.transport();
    if (transport.use_builtin_transports) {
        throw DdsError(source +
                       ": use_builtin_transports is true (<useBuiltinTransports> missing or true). "
                       "Fast DDS's builtin transports announce by multicast on every network "
                       "interface; set <useBuiltinTransports>false</useBuiltinTransports> and list "
                       "explicit <userTransports>");
    }
    if (transport.user_transports.empty()) {
        throw DdsError(source +
                       ": no user transport in the participant profile (<userTransports>)");
    }
    // Fast DDS turns a SIMPLE participant into a client of the servers listed there (and adds
    // them to a SERVER's list), whatever the profile says.
    const auto protocol = qos.wire_protocol().builtin.discovery_config.discoveryProtocol;
    if (!allow_non_loopback && !eprosima::fastdds::rtps::ros_discovery_server_env().empty() &&
        (protocol == DiscoveryProtocol_t::SIMPLE || protocol == DiscoveryProtocol_t::SERVER)) {
        throw DdsError(source + ": the environment variable " +
                       eprosima::fastdds::rtps::DEFAULT_ROS2_MASTER_URI + " is set ('" +
                       eprosima::fastdds::rtps::ros_discovery_server_env() +
                       "'); Fast DDS would send discovery to those servers. Unset it and name "
                       "the servers in a Discovery Server profile instead");
    }
    if (allow_non_loopback)
        return;
    if (uses_explicit_discovery_servers(qos)) {
        check_discovery_server_policy(qos, source);
        return;
    }
    if (uses_explicit_lan_peers(qos)) {
        if (qos.wire_protocol().builtin.initialPeersList.empty()) {
            throw DdsError(source +
                           ": SIMPLE discovery on a LAN address without initialPeersList; Fast "
                           "DDS would then discover by multicast. Name the peers' addresses "
                           "(make_lan_profile.sh --peers)");
        }
        check_discovery_server_policy(qos, source);
        return;
    }

    for (std::size_t i = 0; i < transport.user_transports.size(); ++i) {
        check_loopback_transport(*transport.user_transports[i], i, source);
    }
    const auto& wire = qos.wire_protocol();
    const auto& builtin = wire.builtin;
    if (builtin.initialPeersList.empty()) {
        throw DdsError(source +
                       ": initialPeersList is empty; Fast DDS would then discover by multicast. "
                       "Set the initial peer 127.0.0.1");
    }
    if (builtin.metatrafficUnicastLocatorList.empty()) {
        throw DdsError(
            source +
            ": metatrafficUnicastLocatorList is empty; Fast DDS would then add multicast "
            "discovery locators. Set 127.0.0.1");
    }
    require_loopback(builtin.initialPeersList, "initialPeersList", source);
    require_loopback(builtin.metatrafficUnicastLocatorList, "metatrafficUnicastLocatorList",
                     source);
    require_loopback(wire.default_unicast_locator_list, "defaultUnicastLocatorList", source);
    require_empty(builtin.metatrafficMulticastLocatorList, "metatrafficMulticastLocatorList",
                  source);
    require_empty(wire.default_multicast_locator_list, "defaultMulticastLocatorList", source);
    for (const auto& server : builtin.discovery_config.m_DiscoveryServers) {
        require_loopback(server.metatrafficUnicastLocatorList, "a discovery server's locators",
                         source);
        require_empty(server.metatrafficMulticastLocatorList,
                      "a discovery server's multicast locators", source);
    }
    if (!builtin.metatraffic_external_unicast_locators.empty() ||
        !wire.default_external_unicast_locators.empty()) {
        throw DdsError(source +
                       ": external locators are not allowed under the loopback-only policy");
    }
}

DomainParticipantQos load_participant_qos(const DdsSettings& settings) {
    const std::string& path = settings.profile_path;
    const std::string source = "DDS profile '" + path + "'";
    if (path.empty())
        throw DdsError("DDS profile path is empty");
    if (!file_is_readable(path)) {
        throw DdsError(source + " does not exist or is not readable");
    }
    auto* factory = DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(path) != ReturnCode::RETCODE_OK) {
        throw DdsError(source +
                       " could not be loaded (invalid XML, or a profile/transport id already "
                       "loaded from another file)");
    }
    if (!file_mentions_profile(path, settings.participant_profile)) {
        throw DdsError(source + " defines no participant profile_name=\"" +
                       settings.participant_profile + "\"");
    }
    DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(settings.participant_profile, qos) !=
        ReturnCode::RETCODE_OK) {
        throw DdsError(source + ": participant profile '" + settings.participant_profile +
                       "' not found");
    }
    check_transport_policy(qos, source, settings.allow_non_loopback);
    raise_initial_peers_range(qos, source);
    return qos;
}

namespace {

// Fast DDS gives a new participant the lowest index whose ports are free, and the shared-memory
// port of that index is the file /dev/shm/fastrtps_port<user unicast port>. A process killed
// with SIGKILL leaves its port file behind, and its successor (a restarted coordinator) then
// reopened it: sometimes the other processes never delivered to it again (docs/protocol.md,
// "Operational notes"). So the index is chosen here: the lowest one (below the unicast discovery
// range) with no port file, live or stale; -1 (Fast DDS's choice) if there is none.
std::int32_t participant_index_without_port_file(const DomainParticipantQos& qos, int domain) {
    const auto& port = qos.wire_protocol().port;
    for (std::uint32_t index = 0; index < kMinInitialPeersRange; ++index) {
        const std::uint32_t user_port = port.portBase +
                                        port.domainIDGain * static_cast<std::uint32_t>(domain) +
                                        port.offsetd3 + port.participantIDGain * index;
        struct stat info {};
        const std::string file = "/dev/shm/fastrtps_port" + std::to_string(user_port);
        if (::stat(file.c_str(), &info) != 0)
            return static_cast<std::int32_t>(index);
    }
    return -1;
}

}  // namespace

ParticipantHandle make_participant(const DdsSettings& settings, const std::string& name) {
    if (settings.domain < 0 || settings.domain > kMaxDomainId) {
        throw DdsError("DDS domain " + std::to_string(settings.domain) + " is outside [0, " +
                       std::to_string(kMaxDomainId) + "]");
    }
    DomainParticipantQos qos = load_participant_qos(settings);
    require_whitelisted_addresses_here(qos, "DDS profile '" + settings.profile_path + "'");
    qos.name(name);
    if (qos.wire_protocol().participant_id < 0) {
        qos.wire_protocol().participant_id =
            participant_index_without_port_file(qos, settings.domain);
    }
    auto* factory = DomainParticipantFactory::get_instance();
    DomainParticipant* participant = factory->create_participant(
        static_cast<eprosima::fastdds::dds::DomainId_t>(settings.domain), qos);
    if (participant == nullptr) {
        throw DdsError("create_participant failed for '" + name + "' on domain " +
                       std::to_string(settings.domain) + " with profile '" + settings.profile_path +
                       "'");
    }
    spdlog::debug("DDS participant '{}' on domain {} (profile {})", name, settings.domain,
                  settings.profile_path);
    return ParticipantHandle(participant, [](DomainParticipant* p) {
        p->delete_contained_entities();
        DomainParticipantFactory::get_instance()->delete_participant(p);
    });
}

}  // namespace trajswarm::dds
