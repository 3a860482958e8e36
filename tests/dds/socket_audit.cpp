#include "socket_audit.hpp"

#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace trajswarm::dds::test {

namespace {

std::set<std::string> own_socket_inodes() {
    std::set<std::string> inodes;
    DIR* dir = opendir("/proc/self/fd");
    if (dir == nullptr)
        return inodes;
    while (dirent* entry = readdir(dir)) {
        const std::string link_path = std::string("/proc/self/fd/") + entry->d_name;
        char target[256];
        const ssize_t n = readlink(link_path.c_str(), target, sizeof(target) - 1);
        if (n <= 0)
            continue;
        const std::string text(target, static_cast<std::size_t>(n));
        if (text.rfind("socket:[", 0) == 0)
            inodes.insert(text.substr(8, text.size() - 9));
    }
    closedir(dir);
    return inodes;
}

// /proc/net/udp prints the IPv4 address as the hex of a host-order (little-endian) u32.
std::string ipv4_from_hex(const std::string& hex) {
    const unsigned long value = std::stoul(hex, nullptr, 16);
    std::ostringstream out;
    out << (value & 0xff) << '.' << ((value >> 8) & 0xff) << '.' << ((value >> 16) & 0xff) << '.'
        << ((value >> 24) & 0xff);
    return out.str();
}

void audit_table(const std::string& table, bool ipv6, const std::set<std::string>& inodes,
                 SocketAudit& audit) {
    std::ifstream in("/proc/self/net/" + table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::istringstream fields(line);
        std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
        fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >>
            timeout >> inode;
        if (inodes.count(inode) == 0)
            continue;
        const std::string address_hex = local.substr(0, local.find(':'));
        const unsigned port =
            static_cast<unsigned>(std::stoul(local.substr(local.find(':') + 1), nullptr, 16));
        bool loopback = false;
        std::string address;
        if (!ipv6) {
            address = ipv4_from_hex(address_hex);
            loopback = address.rfind("127.", 0) == 0;
        } else {
            address = address_hex;
            loopback = address_hex == "00000000000000000000000001000000";  // ::1
        }
        if (loopback) {
            ++audit.loopback_sockets;
        } else {
            audit.other_sockets.push_back(table + " " + address + ":" + std::to_string(port));
        }
    }
}

}  // namespace

SocketAudit audit_own_sockets() {
    const std::set<std::string> inodes = own_socket_inodes();
    SocketAudit audit;
    audit_table("udp", false, inodes, audit);
    audit_table("tcp", false, inodes, audit);
    audit_table("udp6", true, inodes, audit);
    audit_table("tcp6", true, inodes, audit);
    return audit;
}

std::vector<std::pair<std::string, unsigned long long>> non_loopback_tx_packets() {
    std::vector<std::pair<std::string, unsigned long long>> counters;
    std::ifstream in("/proc/net/dev");
    std::string line;
    std::getline(in, line);
    std::getline(in, line);
    while (std::getline(in, line)) {
        const auto colon = line.find(':');
        if (colon == std::string::npos)
            continue;
        std::string name = line.substr(0, colon);
        name.erase(0, name.find_first_not_of(' '));
        std::istringstream fields(line.substr(colon + 1));
        unsigned long long value = 0, tx_packets = 0;
        for (int i = 0; i < 10 && fields >> value; ++i) {
            if (i == 9)
                tx_packets = value;  // rx: 8 fields, then tx bytes, tx packets
        }
        if (name != "lo")
            counters.emplace_back(name, tx_packets);
    }
    return counters;
}

}  // namespace trajswarm::dds::test
