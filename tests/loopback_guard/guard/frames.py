"""Classification of captured frames (pure functions: selftest covers them) and their tally."""

import socket
import struct
import time

from .constants import (
    DDS_MULTICAST_GROUPS, ETH_P_IP, ETH_P_IPV6, ETHERNET_LIKE, IPPROTO_UDP, MAX_RECORDED_FRAMES,
    PACKET_OUTGOING, RTPS_MAGIC, VLAN_ETHERTYPES)


def _udp_fields(data, l4, proto, first_fragment):
    """UDP ports and whether the payload starts with the RTPS magic; None fields if truncated."""
    if proto != IPPROTO_UDP:
        return None, None, False
    if not first_fragment or len(data) < l4 + 8:
        # Later fragments carry no UDP header; the first fragment of the datagram is counted.
        return None, None, False
    sport, dport = struct.unpack_from("!HH", data, l4)
    return sport, dport, data[l4 + 8 : l4 + 12] == RTPS_MAGIC


def _parse_ipv4(data, off):
    if len(data) < off + 20 or data[off] >> 4 != 4:
        return {"unparsed": "not an IPv4 header"}
    ihl = (data[off] & 0x0F) * 4
    if ihl < 20:
        return {"unparsed": "bad IPv4 header length"}
    total_length, flags_fragment = struct.unpack_from("!H2xH", data, off + 2)
    proto = data[off + 9]
    src = socket.inet_ntop(socket.AF_INET, data[off + 12 : off + 16])
    dst = socket.inet_ntop(socket.AF_INET, data[off + 16 : off + 20])
    first_fragment = (flags_fragment & 0x1FFF) == 0
    sport, dport, rtps = _udp_fields(data, off + ihl, proto, first_fragment)
    return {"l3": "ipv4", "proto": proto, "src": src, "dst": dst, "sport": sport,
            "dport": dport, "rtps": rtps, "ip_length": total_length}


def _parse_ipv6(data, off):
    if len(data) < off + 40 or data[off] >> 4 != 6:
        return {"unparsed": "not an IPv6 header"}
    payload_length = struct.unpack_from("!H", data, off + 4)[0]
    next_header = data[off + 6]
    src = socket.inet_ntop(socket.AF_INET6, data[off + 8 : off + 24])
    dst = socket.inet_ntop(socket.AF_INET6, data[off + 24 : off + 40])
    pos = off + 40
    first_fragment = True
    # Walk the extension headers (bounded) to the transport header.
    for _ in range(8):
        if next_header in (0, 43, 60) and len(data) >= pos + 2:  # hop-by-hop, routing, dest opts
            next_header, pos = data[pos], pos + (data[pos + 1] + 1) * 8
        elif next_header == 44 and len(data) >= pos + 8:  # fragment
            first_fragment = (struct.unpack_from("!H", data, pos + 2)[0] >> 3) == 0
            next_header, pos = data[pos], pos + 8
        elif next_header == 51 and len(data) >= pos + 2:  # authentication header
            next_header, pos = data[pos], pos + (data[pos + 1] + 2) * 4
        else:
            break
    sport, dport, rtps = _udp_fields(data, pos, next_header, first_fragment)
    return {"l3": "ipv6", "proto": next_header, "src": src, "dst": dst, "sport": sport,
            "dport": dport, "rtps": rtps, "ip_length": payload_length + 40}


def classify(data, hatype, protocol):
    """What one captured frame is: None if not IP, {"unparsed": why} if IP that cannot be read,
    else the IP/UDP fields plus "rtps" and "dds_multicast". protocol is sll_protocol."""
    if hatype in ETHERNET_LIKE:
        if len(data) < 14:
            return {"unparsed": "runt Ethernet frame"}
        ethertype, off = struct.unpack_from("!H", data, 12)[0], 14
        # Up to two VLAN tags (802.1ad outer, 802.1Q inner) in software-tagged frames.
        for _ in range(2):
            if ethertype in VLAN_ETHERTYPES and len(data) >= off + 4:
                ethertype, off = struct.unpack_from("!H", data, off + 2)[0], off + 4
    else:
        # Link types without an Ethernet header (tun, ip tunnels): trust sll_protocol and expect
        # the IP header at once; anything else is reported as unparsed for this link type.
        ethertype, off = protocol, 0
    if ethertype == ETH_P_IP:
        info = _parse_ipv4(data, off)
    elif ethertype == ETH_P_IPV6:
        info = _parse_ipv6(data, off)
    else:
        return None
    if "unparsed" not in info:
        info["dds_multicast"] = info["proto"] == IPPROTO_UDP and info["dst"] in DDS_MULTICAST_GROUPS
    return info


def _new_counts():
    return {"frames": 0, "ip": 0, "udp": 0, "rtps": 0, "dds_multicast": 0, "unparsed": 0,
            "classifier_errors": 0}


class Tally:
    """Counts per interface and direction, and the first offending frames."""

    def __init__(self, exempt=()):
        self.exempt = set(exempt)  # interfaces whose frames never offend (lo)
        self.counts = {}
        self.link_types = {}
        self.offending = []
        self.offending_total = 0
        self.incoming_rtps = []
        self.unparsed = []
        self.errors = []
        self.started = time.monotonic()

    def _record(self, where, entry):
        if len(where) < MAX_RECORDED_FRAMES:
            where.append(entry)

    def handle(self, data, address):
        """One frame from recvfrom on an AF_PACKET socket. Never raises on frame contents."""
        ifname, protocol, pkttype, hatype = address[:4]
        ifname = ifname or "(interface gone)"
        direction = "out" if pkttype == PACKET_OUTGOING else "in"
        per_link = self.counts.setdefault(ifname, {"out": _new_counts(), "in": _new_counts()})
        counts = per_link[direction]
        counts["frames"] += 1
        self.link_types[ifname] = hatype
        try:
            info = classify(data, hatype, protocol)
        except Exception as error:  # a frame we did not foresee must not stop the capture
            counts["classifier_errors"] += 1
            self._record(self.errors, {"iface": ifname, "direction": direction,
                                       "error": repr(error), "frame": bytes(data[:64]).hex()})
            return None
        if info is None:
            return None
        if "unparsed" in info:
            counts["unparsed"] += 1
            self._record(self.unparsed, {"iface": ifname, "direction": direction,
                                         "link_type": hatype, "why": info["unparsed"],
                                         "frame": bytes(data[:64]).hex()})
            return info
        counts["ip"] += 1
        counts["udp"] += info["proto"] == IPPROTO_UDP
        counts["rtps"] += info["rtps"]
        counts["dds_multicast"] += info["dds_multicast"]
        if info["rtps"] or info["dds_multicast"]:
            entry = {"t": round(time.monotonic() - self.started, 3), "iface": ifname,
                     "direction": direction,
                     "kind": "+".join(k for k in ("rtps", "dds_multicast") if info[k])}
            entry.update((k, info[k]) for k in ("l3", "src", "sport", "dst", "dport", "ip_length"))
            if direction == "out" and ifname not in self.exempt:
                self.offending_total += 1
                self._record(self.offending, entry)
            elif direction == "in":
                self._record(self.incoming_rtps, entry)
        return info
