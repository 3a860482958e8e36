#pragma once
// The fixture of the profile-guard tests (test_dds_profile_guard*.cpp, one executable): profile
// files written from parts with names unique to the case, make_participant expected to refuse
// them with a message, and the refusal to run on a host that has one of the test's LAN addresses.
#include <arpa/inet.h>
#include <ifaddrs.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/participant.hpp"

namespace trajswarm::dds::test {

inline constexpr int kDomain = 205;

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
inline std::string client_of(const std::string& server_locators) {
    return "<discovery_config><discoveryProtocol>CLIENT</discoveryProtocol><discoveryServersList>"
           "<RemoteServer prefix=\"44.53.00.5f.45.50.52.4f.53.49.4d.41\">" +
           server_locators + "</RemoteServer></discoveryServersList></discovery_config>";
}

inline std::string server_unicast(const std::string& address) {
    return "<metatrafficUnicastLocatorList><locator><udpv4><address>" + address +
           "</address><port>11811</port></udpv4></locator></metatrafficUnicastLocatorList>";
}

inline std::string replace_all(std::string text, const std::string& from, const std::string& to) {
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
        text.replace(at, from.size(), to);
    }
    return text;
}

// Whether any interface of this host (network namespace) has this IPv4 address.
inline bool configured_here(const std::string& address) {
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
        EXPECT_TRUE(eprosima::fastdds::dds::DomainParticipantFactory::get_instance()
                        ->lookup_participants(kDomain)
                        .empty());
    }

    std::string directory_;
    std::vector<std::string> files_;
};

}  // namespace trajswarm::dds::test
