// The profile guard on LAN profiles: a Discovery Server client or server, or SIMPLE discovery with
// named peers, is accepted without allow_non_loopback when every address is definite unicast, and
// refused otherwise; what deploy/dds/make_lan_profile.sh generates passes it and says what it was
// asked. Every address is in 198.51.100.0/24 (TEST-NET-2), none of this host's (see the fixture).
#include <cstdio>
#include <string>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>

#include "profile_guard_fixture.hpp"
#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/participant.hpp"

namespace trajswarm::dds {
namespace {

using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
using eprosima::fastrtps::rtps::IPLocator;
using namespace test;

// --- Discovery Server (LAN) profiles: accepted without allow_non_loopback, unicast only. ---

TEST_F(ProfileGuard, DiscoveryServerClientWithLanAddressesIsAccepted) {
    const auto settings =
        write_profile({kLanUdp, client_of(server_unicast("198.51.100.1")) + kLanMetatraffic,
                       std::string(kUserTransport) + kNoBuiltin});
    ASSERT_FALSE(settings.allow_non_loopback);
    const auto qos = load_participant_qos(settings);
    const auto& discovery = qos.wire_protocol().builtin.discovery_config;
    EXPECT_EQ(discovery.discoveryProtocol, DiscoveryProtocol_t::CLIENT);
    ASSERT_EQ(discovery.m_DiscoveryServers.size(), 1u);
    const auto& server = discovery.m_DiscoveryServers.front().metatrafficUnicastLocatorList;
    ASSERT_EQ(server.size(), 1u);
    EXPECT_EQ(IPLocator::toIPv4string(*server.begin()), "198.51.100.1");
    EXPECT_EQ(IPLocator::getPhysicalPort(*server.begin()), 11811u);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
}

// Fast DDS would start without any working transport; make_participant refuses instead.
TEST_F(ProfileGuard, DiscoveryServerClientOnAnAddressNotHereIsRefused) {
    const auto settings =
        write_profile({kLanUdp, client_of(server_unicast("198.51.100.1")) + kLanMetatraffic,
                       std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "whitelists 198.51.100.2",
                              "which no interface that is up has on this host"});
}

// The same addresses with SIMPLE discovery and named peers: the other LAN opt-in (what the
// secure LAN profiles use), checked like a Discovery Server profile.
TEST_F(ProfileGuard, NamedLanPeersAreAccepted) {
    const auto settings = write_profile(
        {kLanUdp,
         std::string(kLanMetatraffic) +
             "<initialPeersList><locator><udpv4><address>198.51.100.1</address></udpv4></locator>"
             "</initialPeersList>",
         std::string(kUserTransport) + kNoBuiltin});
    ASSERT_FALSE(settings.allow_non_loopback);
    const auto qos = load_participant_qos(settings);
    const auto& builtin = qos.wire_protocol().builtin;
    EXPECT_EQ(builtin.discovery_config.discoveryProtocol, DiscoveryProtocol_t::SIMPLE);
    ASSERT_EQ(builtin.initialPeersList.size(), 1u);
    EXPECT_EQ(IPLocator::toIPv4string(*builtin.initialPeersList.begin()), "198.51.100.1");
    // Accepted by the policy, but this host has not the address: no participant.
    expect_refused(settings, {settings.profile_path, "whitelists 198.51.100.2",
                              "which no interface that is up has on this host"});
}

TEST_F(ProfileGuard, NamedLanPeersWithoutInitialPeersAreRefused) {
    const auto settings =
        write_profile({kLanUdp, kLanMetatraffic, std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "without initialPeersList", "multicast"});
}

TEST_F(ProfileGuard, NamedLanPeersWithAMulticastPeerAreRefused) {
    const auto settings = write_profile(
        {kLanUdp,
         std::string(kLanMetatraffic) +
             "<initialPeersList><locator><udpv4><address>239.255.0.1</address></udpv4></locator>"
             "</initialPeersList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "initialPeersList", "239.255.0.1"});
}

TEST_F(ProfileGuard, NamedLanPeersWithAMulticastLocatorAreRefused) {
    const auto settings = write_profile(
        {kLanUdp,
         std::string(kLanMetatraffic) +
             "<initialPeersList><locator><udpv4><address>198.51.100.1</address></udpv4></locator>"
             "</initialPeersList>"
             "<metatrafficMulticastLocatorList><locator><udpv4><address>239.255.0.1</address>"
             "</udpv4></locator></metatrafficMulticastLocatorList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "metatrafficMulticastLocatorList"});
}

TEST_F(ProfileGuard, DiscoveryServerClientWithBuiltinTransportsIsRefused) {
    const auto settings = write_profile(
        {kLanUdp, client_of(server_unicast("198.51.100.1")) + kLanMetatraffic,
         std::string(kUserTransport) + "<useBuiltinTransports>true</useBuiltinTransports>"});
    expect_refused(settings, {settings.profile_path, "use_builtin_transports is true"});
}

TEST_F(ProfileGuard, DiscoveryServerClientWithoutWhitelistIsRefused) {
    const auto settings =
        write_profile({"<transport_descriptor><transport_id>ID</transport_id><type>UDPv4</type>"
                       "</transport_descriptor>",
                       client_of(server_unicast("198.51.100.1")) + kLanMetatraffic,
                       std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "no interfaceWhiteList"});
}

TEST_F(ProfileGuard, DiscoveryServerClientWhitelistingAnyIsRefused) {
    const auto settings =
        write_profile({"<transport_descriptor><transport_id>ID</transport_id><type>UDPv4</type>"
                       "<interfaceWhiteList><address>0.0.0.0</address></interfaceWhiteList>"
                       "</transport_descriptor>",
                       client_of(server_unicast("198.51.100.1")) + kLanMetatraffic,
                       std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "'0.0.0.0'", "not one definite unicast"});
}

TEST_F(ProfileGuard, DiscoveryServerClientWithMulticastLocatorIsRefused) {
    const auto settings = write_profile(
        {kLanUdp,
         client_of(server_unicast("198.51.100.1")) + kLanMetatraffic +
             "<metatrafficMulticastLocatorList><locator><udpv4><address>239.255.0.1</address>"
             "</udpv4></locator></metatrafficMulticastLocatorList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "metatrafficMulticastLocatorList"});
}

TEST_F(ProfileGuard, MulticastDiscoveryServerLocatorIsRefused) {
    const auto settings =
        write_profile({kLanUdp, client_of(server_unicast("239.255.0.1")) + kLanMetatraffic,
                       std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings,
                   {settings.profile_path, "a discovery server's locators", "239.255.0.1"});
}

TEST_F(ProfileGuard, DiscoveryServerClientWithMulticastInitialPeerIsRefused) {
    const auto settings = write_profile(
        {kLanUdp,
         client_of(server_unicast("198.51.100.1")) + kLanMetatraffic +
             "<initialPeersList><locator><udpv4><address>239.255.0.1</address></udpv4>"
             "</locator></initialPeersList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "initialPeersList", "239.255.0.1"});
}

// Without explicit unicast listening locators Fast DDS would add its multicast defaults.
TEST_F(ProfileGuard, DiscoveryServerClientWithoutMetatrafficUnicastIsRefused) {
    const auto settings = write_profile({kLanUdp, client_of(server_unicast("198.51.100.1")),
                                         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "metatrafficUnicastLocatorList is empty"});
}

TEST_F(ProfileGuard, DiscoveryServerClientWithAnyMetatrafficIsRefused) {
    const auto settings = write_profile(
        {kLanUdp,
         client_of(server_unicast("198.51.100.1")) +
             "<metatrafficUnicastLocatorList><locator><udpv4><address>0.0.0.0</address></udpv4>"
             "</locator></metatrafficUnicastLocatorList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "metatrafficUnicastLocatorList", "0.0.0.0"});
}

TEST_F(ProfileGuard, DiscoveryServerClientOverUdpv6IsRefused) {
    const auto settings =
        write_profile({"<transport_descriptor><transport_id>ID</transport_id><type>UDPv6</type>"
                       "</transport_descriptor>",
                       client_of(server_unicast("198.51.100.1")) + kLanMetatraffic,
                       std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "neither SHM nor UDPv4"});
}

// What deploy/dds/make_lan_profile.sh writes, renamed so that it can share the process with the
// shipped profile (profile names and transport ids are global in Fast DDS).
class GeneratedLanProfile : public ProfileGuard {
  protected:
    std::string generate(const std::string& arguments) {
        const std::string command =
            "bash " TRAJSWARM_DEPLOY_DIR "/dds/make_lan_profile.sh " + arguments + " 2>&1";
        FILE* pipe = popen(command.c_str(), "r");
        EXPECT_NE(pipe, nullptr);
        std::string output;
        char buffer[4096];
        for (std::size_t n; pipe && (n = fread(buffer, 1, sizeof(buffer), pipe)) > 0;)
            output.append(buffer, n);
        exit_status_ = pipe ? pclose(pipe) : -1;
        return output;
    }

    // A generated host profile (participant trajswarm_participant, transport trajswarm_udp_lan)
    // under the names of `id`, loaded; checks what every one has: no builtin transports, one
    // UDPv4 transport whitelisted to `local_ip`, metatraffic on `local_ip` only, no multicast.
    eprosima::fastdds::dds::DomainParticipantQos load_host_profile(const std::string& arguments,
                                                                   const std::string& id,
                                                                   const std::string& local_ip) {
        std::string xml = generate(arguments);
        EXPECT_EQ(exit_status_, 0) << xml;
        xml = replace_all(xml, "\"trajswarm_participant\"", "\"" + id + "\"");
        xml = replace_all(xml, ">trajswarm_udp_lan<", ">" + id + "_udp<");
        const auto qos = load_participant_qos(write_file(id, xml));
        EXPECT_FALSE(qos.transport().use_builtin_transports);
        EXPECT_EQ(qos.transport().user_transports.size(), 1u);
        const auto* udp =
            qos.transport().user_transports.empty()
                ? nullptr
                : dynamic_cast<UDPv4TransportDescriptor*>(qos.transport().user_transports[0].get());
        EXPECT_NE(udp, nullptr);
        if (udp != nullptr) {
            EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{local_ip});
        }
        const auto& builtin = qos.wire_protocol().builtin;
        EXPECT_EQ(builtin.metatrafficUnicastLocatorList.size(), 1u);
        if (!builtin.metatrafficUnicastLocatorList.empty()) {
            EXPECT_EQ(IPLocator::toIPv4string(*builtin.metatrafficUnicastLocatorList.begin()),
                      local_ip);
        }
        EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
        return qos;
    }
    int exit_status_ = -1;
};

TEST_F(GeneratedLanProfile, ClientProfileIsAcceptedAndSaysWhatItWasAsked) {
    const auto qos = load_host_profile("198.51.100.1 11811 198.51.100.2", "generated_lan_client",
                                       "198.51.100.2");
    const auto& builtin = qos.wire_protocol().builtin;
    EXPECT_EQ(builtin.discovery_config.discoveryProtocol, DiscoveryProtocol_t::CLIENT);
    ASSERT_EQ(builtin.discovery_config.m_DiscoveryServers.size(), 1u);
    const auto& server = builtin.discovery_config.m_DiscoveryServers.front();
    std::ostringstream prefix;
    prefix << server.guidPrefix;
    EXPECT_EQ(prefix.str(), "44.53.00.5f.45.50.52.4f.53.49.4d.41");
    ASSERT_EQ(server.metatrafficUnicastLocatorList.size(), 1u);
    EXPECT_EQ(IPLocator::toIPv4string(*server.metatrafficUnicastLocatorList.begin()),
              "198.51.100.1");
    EXPECT_EQ(IPLocator::getPhysicalPort(*server.metatrafficUnicastLocatorList.begin()), 11811u);
}

TEST_F(GeneratedLanProfile, ServerProfileIsAcceptedWithTheServerIdPrefix) {
    std::string xml = generate("--server-id 2 --server 198.51.100.1 14520");
    ASSERT_EQ(exit_status_, 0) << xml;
    xml = replace_all(xml, "\"trajswarm_discovery_server\"", "\"generated_lan_server\"");
    xml = replace_all(xml, ">trajswarm_udp_discovery_server<", ">generated_lan_server_udp<");
    auto settings = write_file("generated_lan_server", xml);
    const auto qos = load_participant_qos(settings);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
    EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.discoveryProtocol,
              DiscoveryProtocol_t::SERVER);
    std::ostringstream prefix;
    prefix << qos.wire_protocol().prefix;
    EXPECT_EQ(prefix.str(), "44.53.02.5f.45.50.52.4f.53.49.4d.41");
    const auto& listening = qos.wire_protocol().builtin.metatrafficUnicastLocatorList;
    ASSERT_EQ(listening.size(), 1u);
    EXPECT_EQ(IPLocator::toIPv4string(*listening.begin()), "198.51.100.1");
    EXPECT_EQ(IPLocator::getPhysicalPort(*listening.begin()), 14520u);
}

TEST_F(GeneratedLanProfile, NamedPeersProfileIsAcceptedAndListsEveryPeerOnce) {
    const auto qos =
        load_host_profile("--peers 198.51.100.2 198.51.100.1 198.51.100.2 198.51.100.7",
                          "generated_lan_peers", "198.51.100.2");
    const auto& builtin = qos.wire_protocol().builtin;
    EXPECT_EQ(builtin.discovery_config.discoveryProtocol, DiscoveryProtocol_t::SIMPLE);
    std::vector<std::string> peers;
    for (const auto& peer : builtin.initialPeersList)
        peers.push_back(IPLocator::toIPv4string(peer));
    EXPECT_EQ(peers, (std::vector<std::string>{"198.51.100.2", "198.51.100.1", "198.51.100.7"}));
    for (const char* arguments :
         {"--peers 198.51.100.2", "--peers 198.51.100.2 239.255.0.1",
          "--peers 0.0.0.0 198.51.100.1", "--server --peers 198.51.100.1 198.51.100.2"}) {
        const std::string output = generate(arguments);
        EXPECT_NE(exit_status_, 0) << arguments << ": " << output;
        EXPECT_EQ(output.find("<profiles"), std::string::npos) << arguments;
    }
}

TEST_F(GeneratedLanProfile, GeneratorRefusesAddressesThatAreNotOneInterface) {
    for (const char* arguments :
         {"0.0.0.0 11811 198.51.100.2", "198.51.100.1 11811 239.255.0.1",
          "198.51.100.1 0 198.51.100.2", "198.51.100.1 11811 198.51.100.300",
          "198.51.100.1 11811 lan-host", "198.51.100.1 11811"}) {
        const std::string output = generate(arguments);
        EXPECT_NE(exit_status_, 0) << arguments << ": " << output;
        EXPECT_EQ(output.find("<profiles"), std::string::npos) << arguments;
    }
}

}  // namespace
}  // namespace trajswarm::dds
