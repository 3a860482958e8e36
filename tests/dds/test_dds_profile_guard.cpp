// The profile guard: make_participant() only ever creates participants from an explicitly loaded
// profile that is loopback-only, and says which file is wrong otherwise. Discovery Server and
// named-peer (LAN) profiles: test_dds_profile_guard_lan.cpp.
#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "profile_guard_fixture.hpp"
#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/participant.hpp"

namespace trajswarm::dds {
namespace {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using namespace test;

TEST_F(ProfileGuard, MissingFileIsNamed) {
    DdsSettings settings;
    settings.domain = kDomain;
    settings.profile_path = directory_ + "/does_not_exist.xml";
    expect_refused(settings, {settings.profile_path, "does not exist"});
}

TEST_F(ProfileGuard, MalformedXmlIsNamed) {
    const auto settings = write_file("malformed", "<profiles><participant profile_name=");
    expect_refused(settings, {settings.profile_path, "could not be loaded"});
}

TEST_F(ProfileGuard, MissingProfileNameIsNamed) {
    auto settings =
        write_profile({kLoopbackUdp, kLoopbackBuiltin, std::string(kUserTransport) + kNoBuiltin});
    settings.participant_profile = "no_such_profile";
    expect_refused(settings, {settings.profile_path, "no_such_profile"});
}

TEST_F(ProfileGuard, BuiltinTransportsEnabledIsRefused) {
    const auto settings = write_profile(
        {kLoopbackUdp, kLoopbackBuiltin,
         std::string(kUserTransport) + "<useBuiltinTransports>true</useBuiltinTransports>"});
    expect_refused(settings, {settings.profile_path, "use_builtin_transports is true"});
}

// Fast DDS's default is true: leaving the element out must be refused as well.
TEST_F(ProfileGuard, BuiltinTransportsByOmissionIsRefused) {
    const auto settings = write_profile({kLoopbackUdp, kLoopbackBuiltin, kUserTransport});
    expect_refused(settings, {settings.profile_path, "use_builtin_transports is true"});
}

TEST_F(ProfileGuard, NoUserTransportIsRefused) {
    const auto settings = write_profile({kLoopbackUdp, kLoopbackBuiltin, kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "no user transport"});
}

TEST_F(ProfileGuard, UdpWithoutWhitelistIsRefused) {
    const auto settings =
        write_profile({"<transport_descriptor><transport_id>ID</transport_id><type>UDPv4</type>"
                       "</transport_descriptor>",
                       kLoopbackBuiltin, std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "no interfaceWhiteList"});
}

TEST_F(ProfileGuard, NonLoopbackWhitelistIsRefusedUnlessAllowed) {
    auto settings =
        write_profile({"<transport_descriptor><transport_id>ID</transport_id><type>UDPv4</type>"
                       "<interfaceWhiteList><address>198.51.100.2</address></interfaceWhiteList>"
                       "</transport_descriptor>",
                       kLoopbackBuiltin, std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "198.51.100.2"});
    // The LAN opt-in skips only the loopback checks; the profile is loaded, nothing is created.
    settings.allow_non_loopback = true;
    const auto qos = load_participant_qos(settings);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
}

TEST_F(ProfileGuard, MulticastLocatorIsRefused) {
    const auto settings = write_profile(
        {kLoopbackUdp,
         std::string(kLoopbackBuiltin) +
             "<metatrafficMulticastLocatorList><locator><udpv4><address>239.255.0.1</address>"
             "</udpv4></locator></metatrafficMulticastLocatorList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "metatrafficMulticastLocatorList"});
}

TEST_F(ProfileGuard, NonLoopbackInitialPeerIsRefused) {
    const auto settings = write_profile(
        {kLoopbackUdp,
         "<metatrafficUnicastLocatorList><locator><udpv4><address>127.0.0.1</address></udpv4>"
         "</locator></metatrafficUnicastLocatorList>"
         "<initialPeersList><locator><udpv4><address>198.51.100.7</address></udpv4></locator>"
         "</initialPeersList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "initialPeersList", "198.51.100.7"});
}

TEST_F(ProfileGuard, EmptyInitialPeersIsRefused) {
    const auto settings = write_profile(
        {kLoopbackUdp,
         "<metatrafficUnicastLocatorList><locator><udpv4><address>127.0.0.1</address></udpv4>"
         "</locator></metatrafficUnicastLocatorList>",
         std::string(kUserTransport) + kNoBuiltin});
    expect_refused(settings, {settings.profile_path, "initialPeersList is empty"});
}

TEST_F(ProfileGuard, DomainOutOfRangeIsRefused) {
    DdsSettings settings;
    settings.domain = kMaxDomainId + 1;
    EXPECT_THROW(make_participant(settings, "guard_test"), DdsError);
}

TEST_F(ProfileGuard, SmallInitialPeersRangeIsRaised) {
    const auto settings =
        write_profile({kLoopbackUdp, kLoopbackBuiltin, std::string(kUserTransport) + kNoBuiltin});
    const auto qos = load_participant_qos(settings);
    ASSERT_EQ(qos.transport().user_transports.size(), 1u);
    // Fast DDS's default is 4: only participant indexes 0-3 would be probed.
    EXPECT_EQ(qos.transport().user_transports[0]->max_initial_peers_range(), kMinInitialPeersRange);
}

TEST_F(ProfileGuard, DefaultProfilePathFollowsEnvironment) {
    ASSERT_EQ(setenv("TRAJSWARM_DDS_PROFILE", "/somewhere/else.xml", 1), 0);
    EXPECT_EQ(default_profile_path(), "/somewhere/else.xml");
    ASSERT_EQ(unsetenv("TRAJSWARM_DDS_PROFILE"), 0);
    EXPECT_EQ(default_profile_path(), TRAJSWARM_DEPLOY_DIR "/dds/loopback.xml");
}

// The shipped profile: shared memory + UDPv4 on 127.0.0.1, and it really creates a participant.
TEST_F(ProfileGuard, ShippedProfileIsLoopbackOnlyAndWorks) {
    DdsSettings settings;
    settings.domain = kDomain;
    settings.profile_path = TRAJSWARM_DEPLOY_DIR "/dds/loopback.xml";
    const auto qos = load_participant_qos(settings);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
    ASSERT_EQ(qos.transport().user_transports.size(), 2u);
    int shm = 0, udp = 0;
    for (const auto& descriptor : qos.transport().user_transports) {
        EXPECT_GE(descriptor->max_initial_peers_range(), kMinInitialPeersRange);
        if (dynamic_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(
                descriptor.get())) {
            ++shm;
        }
        if (auto* u = dynamic_cast<UDPv4TransportDescriptor*>(descriptor.get())) {
            ++udp;
            EXPECT_EQ(u->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
        }
    }
    EXPECT_EQ(shm, 1);
    EXPECT_EQ(udp, 1);

    auto participant = make_participant(settings, "guard_shipped");
    ASSERT_TRUE(participant);
    EXPECT_EQ(participant->get_domain_id(), static_cast<unsigned>(kDomain));
    EXPECT_EQ(participant->get_qos().name().to_string(), "guard_shipped");
    EXPECT_FALSE(participant->get_qos().transport().use_builtin_transports);
    EXPECT_EQ(DomainParticipantFactory::get_instance()->lookup_participants(kDomain).size(), 1u);
    participant.reset();
    EXPECT_TRUE(DomainParticipantFactory::get_instance()->lookup_participants(kDomain).empty());
}

// Fast DDS turns a SIMPLE participant into a client of the servers in ROS_DISCOVERY_SERVER and
// never forgets a value once read, so this runs in a child process (a plain TEST: the child
// exits without TearDown, a fixture's temporary directory would stay behind).
TEST(ProfileGuardEnvironment, RosDiscoveryServerVariableIsRefusedForLoopbackProfiles) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    DdsSettings settings;
    settings.domain = kDomain;
    settings.profile_path = TRAJSWARM_DEPLOY_DIR "/dds/loopback.xml";
    EXPECT_EXIT(
        {
            setenv("ROS_DISCOVERY_SERVER", "198.51.100.1:11811", 1);
            try {
                load_participant_qos(settings);
            } catch (const DdsError& error) {
                std::fprintf(stderr, "%s\n", error.what());
                std::_Exit(3);
            }
            std::_Exit(0);
        },
        ::testing::ExitedWithCode(3), "ROS_DISCOVERY_SERVER is set \\('198.51.100.1:11811'\\)");
}

}  // namespace
}  // namespace trajswarm::dds
