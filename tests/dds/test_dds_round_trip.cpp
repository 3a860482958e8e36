// Two processes (this test as coordinator, dds_peer as worker) exchanging realistic batches.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "exchange.hpp"
#include "socket_audit.hpp"

namespace trajswarm::dds::test {
namespace {

double percentile(std::vector<double> values, double fraction) {
    std::sort(values.begin(), values.end());
    return values[static_cast<std::size_t>(fraction * static_cast<double>(values.size() - 1))];
}

void run_and_check(ExchangeOptions options, const char* label) {
    options.peer_path = TRAJSWARM_DDS_PEER_PATH;
    const ExchangeResult result = run_coordinator(options);
    for (const auto& error : result.errors)
        ADD_FAILURE() << error;
    EXPECT_EQ(result.worker_exit_code, 0);
    ASSERT_EQ(result.round_trip_us.size(), static_cast<std::size_t>(options.ping_pong_batches));
    EXPECT_GT(result.loopback_sockets, 0);
    std::printf(
        "[%s] %ux%u batch round trip over %zu: p50 %.0f us, p90 %.0f us, max %.0f us; "
        "burst of %d batches in %.1f ms\n",
        label, options.candidates, options.dimension, result.round_trip_us.size(),
        percentile(result.round_trip_us, 0.5), percentile(result.round_trip_us, 0.9),
        percentile(result.round_trip_us, 1.0), options.burst_batches, 1e3 * result.burst_seconds);
}

// The shipped profile (shared memory + UDP 127.0.0.1).
TEST(DdsRoundTrip, LoopbackProfileCarriesBatchesAndLateJoinerState) {
    ExchangeOptions options;
    options.settings.domain = 201;
    options.settings.profile_path = TRAJSWARM_DEPLOY_DIR "/dds/loopback.xml";
    run_and_check(options, "shm+udp");
}

// UDP only: every sample goes through sockets, the 225 KB BestTrajectory in fragments.
TEST(DdsRoundTrip, UdpOnlyProfileCarriesBatchesAndLateJoinerState) {
    ExchangeOptions options;
    options.settings.domain = 206;
    options.settings.profile_path = TRAJSWARM_DDS_TEST_DIR "/profiles/udp_loopback_only.xml";
    options.settings.participant_profile = "trajswarm_test_udp_only";
    run_and_check(options, "udp");
}

// The audit both peers rely on must see what a process binds (binding sends nothing).
TEST(SocketAudit, SeesLoopbackAndWildcardBinds) {
    const SocketAudit before = audit_own_sockets();
    auto bound_socket = [](const char* address) {
        const int fd = socket(AF_INET, SOCK_DGRAM, 0);
        sockaddr_in where{};
        where.sin_family = AF_INET;
        where.sin_port = 0;
        inet_pton(AF_INET, address, &where.sin_addr);
        EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&where), sizeof where), 0);
        return fd;
    };
    const int loopback = bound_socket("127.0.0.1");
    const int wildcard = bound_socket("0.0.0.0");
    const SocketAudit after = audit_own_sockets();
    close(loopback);
    close(wildcard);
    EXPECT_EQ(after.loopback_sockets, before.loopback_sockets + 1);
    ASSERT_EQ(after.other_sockets.size(), before.other_sockets.size() + 1);
    EXPECT_EQ(after.other_sockets.back().rfind("udp 0.0.0.0:", 0), 0u)
        << after.other_sockets.back();
}

}  // namespace
}  // namespace trajswarm::dds::test
