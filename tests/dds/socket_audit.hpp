#pragma once
// Which IP sockets this process has open, read from /proc (independent of Fast DDS): the check that
// nothing is bound to a non-loopback address.
#include <string>
#include <vector>

namespace trajswarm::dds::test {

struct SocketAudit {
    int loopback_sockets = 0;                // UDP/TCP sockets bound to 127.x (or ::1)
    std::vector<std::string> other_sockets;  // "udp 0.0.0.0:7400" ...: anything else
};

SocketAudit audit_own_sockets();

// Transmitted packets per network interface other than "lo", from /proc/net/dev (which shows the
// network namespace of the calling process).
std::vector<std::pair<std::string, unsigned long long>> non_loopback_tx_packets();

}  // namespace trajswarm::dds::test
