// The profile guard: make_participant() only ever creates participants from an explicitly loaded
// profile that is loopback-only, or a Discovery Server (LAN) profile with definite unicast
// addresses, and says which file is wrong otherwise.
#include <arpa/inet.h>
#include <ifaddrs.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/participant.hpp"

namespace trajswarm::dds {
namespace {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
using eprosima::fastrtps::rtps::IPLocator;

constexpr int kDomain = 205;

// Profile names and transport ids are global to the process in Fast DDS: each case gets its own.
struct ProfileParts {
    std::string transports;  // <transport_descriptor> bodies; ID is replaced by a unique id
    std::string builtin;     // contents of <builtin>
    std::string rtps_tail;   // <userTransports>, <useBuiltinTransports>
};

const char* const kLoopbackUdp =
    "<transport_descriptor><transport_id>ID</transport_id><type>UDPv4</type>"
    "<interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>"
    "</transport_descriptor>";
const char* const kLoopbackBuiltin =
    "<metatrafficUnicastLocatorList><locator><udpv4><address>127.0.0.1</address></udpv4>"
    "</locator></metatrafficUnicastLocatorList>"
    "<initialPeersList><locator><udpv4><address>127.0.0.1</address></udpv4></locator>"
    "</initialPeersList>";
const char* const kUserTransport =
    "<userTransports><transport_id>ID</transport_id></userTransports>";
const char* const kNoBuiltin = "<useBuiltinTransports>false</useBuiltinTransports>";

// Discovery Server (LAN) parts, on 198.51.100.0/24 (TEST-NET-2). These profiles are only loaded
// and checked, never used to create a participant; SetUp makes sure this host has none of these
// addresses, so even a guard that wrongly let one through would get no working transport (Fast
// DDS filters out absent whitelisted addresses) and could send nothing.
const char* const kLanUdp =
    "<transport_descriptor><transport_id>ID</transport_id><type>UDPv4</type>"
    "<interfaceWhiteList><address>198.51.100.2</address></interfaceWhiteList>"
    "</transport_descriptor>";
const char* const kLanMetatraffic =
    "<metatrafficUnicastLocatorList><locator><udpv4><address>198.51.100.2</address></udpv4>"
    "</locator></metatrafficUnicastLocatorList>";

// <discovery_config> of a CLIENT whose one server has the given locators.
std::string client_of(const std::string& server_locators) {
    return "<discovery_config><discoveryProtocol>CLIENT</discoveryProtocol><discoveryServersList>"
           "<RemoteServer prefix=\"44.53.00.5f.45.50.52.4f.53.49.4d.41\">" +
           server_locators + "</RemoteServer></discoveryServersList></discovery_config>";
}

std::string server_unicast(const std::string& address) {
    return "<metatrafficUnicastLocatorList><locator><udpv4><address>" + address +
           "</address><port>11811</port></udpv4></locator></metatrafficUnicastLocatorList>";
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
        text.replace(at, from.size(), to);
    }
    return text;
}

// Whether any interface of this host (network namespace) has this IPv4 address.
bool configured_here(const std::string& address) {
    in_addr wanted{};
    if (inet_pton(AF_INET, address.c_str(), &wanted) != 1)
        return false;
    ifaddrs* interfaces = nullptr;
    if (getifaddrs(&interfaces) != 0)
        return true;  // unknown: treat as present, the test then refuses to run
    bool found = false;
    for (const ifaddrs* i = interfaces; i != nullptr; i = i->ifa_next) {
        if (i->ifa_addr != nullptr && i->ifa_addr->sa_family == AF_INET &&
            reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr.s_addr == wanted.s_addr)
            found = true;
    }
    freeifaddrs(interfaces);
    return found;
}

class ProfileGuard : public ::testing::Test {
  protected:
    void SetUp() override {
        for (const char* address : {"198.51.100.1", "198.51.100.2", "198.51.100.7"}) {
            ASSERT_FALSE(configured_here(address))
                << address << " is an address of this host: the test's non-loopback profiles "
                << "would be usable here, refusing to run";
        }
        char pattern[] = "/tmp/trajswarm_dds_guard_XXXXXX";
        ASSERT_NE(mkdtemp(pattern), nullptr);
        directory_ = pattern;
    }
    void TearDown() override {
        for (const auto& file : files_)
            std::remove(file.c_str());
        rmdir(directory_.c_str());
    }

    // Writes a profile file with unique names and returns settings pointing at it.
    DdsSettings write_profile(const ProfileParts& parts) {
        const std::string id = "guard_case_" + std::to_string(files_.size()) + "_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name();
        std::string xml =
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<profiles xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
            "<transport_descriptors>" +
            parts.transports +
            "</transport_descriptors>"
            "<participant profile_name=\"" +
            id + "\"><rtps><builtin>" + parts.builtin + "</builtin>" + parts.rtps_tail +
            "</rtps></participant></profiles>\n";
        xml = replace_all(xml, ">ID<", ">" + id + "_transport<");
        return write_file(id, xml);
    }

    DdsSettings write_file(const std::string& id, const std::string& content) {
        const std::string path = directory_ + "/" + id + ".xml";
        std::ofstream(path) << content;
        files_.push_back(path);
        DdsSettings settings;
        settings.domain = kDomain;
        settings.profile_path = path;
        settings.participant_profile = id;
        return settings;
    }

    // Runs make_participant, expects DdsError containing every fragment, and no participant.
    void expect_refused(const DdsSettings& settings, std::initializer_list<std::string> fragments) {
        try {
            make_participant(settings, "guard_test");
            ADD_FAILURE() << "make_participant accepted " << settings.profile_path;
        } catch (const DdsError& error) {
            const std::string message = error.what();
            for (const auto& fragment : fragments) {
                EXPECT_NE(message.find(fragment), std::string::npos)
                    << "message lacks '" << fragment << "': " << message;
            }
        }
        EXPECT_TRUE(DomainParticipantFactory::get_instance()->lookup_participants(kDomain).empty());
    }

    std::string directory_;
    std::vector<std::string> files_;
};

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
