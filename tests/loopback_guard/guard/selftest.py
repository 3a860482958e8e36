"""The classifier, the tally and the BPF filter on synthetic frames (sends nothing)."""

import random
import socket
import struct

from .capture import _bpf_program, run_bpf
from .constants import (
    ARPHRD_ETHER, ARPHRD_LOOPBACK, ETH_P_IP, ETH_P_IPV6, PACKET_OUTGOING, RTPS_MAGIC, SNAPLEN)
from .frames import Tally, classify


def _ipv4(src, dst, proto, l4, fragment=0):
    header = struct.pack("!BBHHHBBH4s4s", 0x45, 0, 20 + len(l4), 1, fragment, 64, proto, 0,
                         socket.inet_aton(src), socket.inet_aton(dst))
    return header + l4


def _ipv6(src, dst, next_header, l4, extension=b""):
    header = struct.pack("!IHBB16s16s", 6 << 28, len(extension) + len(l4), next_header, 64,
                         socket.inet_pton(socket.AF_INET6, src),
                         socket.inet_pton(socket.AF_INET6, dst))
    return header + extension + l4


def _udp(sport, dport, payload):
    return struct.pack("!HHHH", sport, dport, 8 + len(payload), 0) + payload


def _ether(ethertype, l3, vlan=False):
    head = b"\x02" * 6 + b"\x04" * 6
    if vlan:
        head += struct.pack("!HH", 0x8100, 7)
    return head + struct.pack("!H", ethertype) + l3


def cmd_selftest(args):
    rtps = RTPS_MAGIC + b"\x02\x03\x01\x0f" + b"\x00" * 12
    cases = [
        ("IPv4 unicast RTPS", _ether(ETH_P_IP, _ipv4("192.0.2.2", "192.0.2.9", 17,
                                                     _udp(40000, 7411, rtps))), ARPHRD_ETHER, 0,
         {"rtps": True, "dds_multicast": False, "sport": 40000, "dport": 7411, "dst": "192.0.2.9"}),
        ("IPv4 DDS multicast, no RTPS", _ether(ETH_P_IP, _ipv4("192.0.2.2", "239.255.0.1", 17,
                                                               _udp(40000, 7400, b"SPDP"))),
         ARPHRD_ETHER, 0, {"rtps": False, "dds_multicast": True, "dport": 7400}),
        ("IPv4 RTPS, 802.1Q tag", _ether(ETH_P_IP, _ipv4("192.0.2.2", "192.0.2.9", 17,
                                                         _udp(1, 2, rtps)), vlan=True),
         ARPHRD_ETHER, 0, {"rtps": True, "l3": "ipv4"}),
        ("IPv4 later fragment", _ether(ETH_P_IP, _ipv4("192.0.2.2", "192.0.2.9", 17,
                                                       _udp(1, 2, rtps), fragment=0x20)),
         ARPHRD_ETHER, 0, {"rtps": False, "sport": None}),
        ("IPv4 TCP carrying RTPS bytes", _ether(ETH_P_IP, _ipv4("192.0.2.2", "192.0.2.9", 6,
                                                                b"\x00" * 20 + rtps)),
         ARPHRD_ETHER, 0, {"rtps": False, "dds_multicast": False, "proto": 6}),
        ("IPv4 near miss RTPX", _ether(ETH_P_IP, _ipv4("192.0.2.2", "192.0.2.9", 17,
                                                       _udp(1, 2, b"RTPX...."))),
         ARPHRD_ETHER, 0, {"rtps": False}),
        ("IPv4 UDP payload of 3 bytes", _ether(ETH_P_IP, _ipv4("192.0.2.2", "192.0.2.9", 17,
                                                               _udp(1, 2, b"RTP"))),
         ARPHRD_ETHER, 0, {"rtps": False, "dport": 2}),
        ("IPv6 RTPS after hop-by-hop", _ether(ETH_P_IPV6, _ipv6(
            "fd00::2", "fd00::9", 0, _udp(5, 7411, rtps), extension=bytes([17, 0]) + b"\x00" * 6)),
         ARPHRD_ETHER, 0, {"rtps": True, "l3": "ipv6", "dport": 7411, "dst": "fd00::9"}),
        ("IPv6 DDS multicast", _ether(ETH_P_IPV6, _ipv6("fd00::2", "ff1e::ffff:efff:1", 17,
                                                        _udp(5, 7400, rtps))),
         ARPHRD_ETHER, 0, {"rtps": True, "dds_multicast": True}),
        ("raw IP link (tun)", _ipv4("10.0.0.1", "10.0.0.2", 17, _udp(1, 7411, rtps)), 65534,
         ETH_P_IP, {"rtps": True, "l3": "ipv4"}),
        ("loopback link type", _ether(ETH_P_IP, _ipv4("127.0.0.1", "127.0.0.1", 17,
                                                      _udp(1, 7411, rtps))), ARPHRD_LOOPBACK, 0,
         {"rtps": True}),
    ]
    failures = 0
    for name, frame, hatype, protocol, expected in cases:
        info = classify(frame, hatype, protocol)
        wrong = {k: (info.get(k) if info else None, v) for k, v in expected.items()
                 if not info or info.get(k) != v}
        print("%-32s %s" % (name, "ok" if not wrong else "WRONG (got, want): %s" % wrong))
        failures += bool(wrong)
    for name, frame, hatype, protocol, want in [
            ("ARP is not IP", _ether(0x0806, b"\x00" * 28), ARPHRD_ETHER, 0, None),
            ("runt frame", b"\x01\x02", ARPHRD_ETHER, 0, "unparsed"),
            ("bad IPv4 version", _ether(ETH_P_IP, b"\x65" + b"\x00" * 30), ARPHRD_ETHER, 0,
             "unparsed"),
            ("unknown link header", b"\x00\x01" + b"\x00" * 40, 65534, ETH_P_IP, "unparsed")]:
        info = classify(frame, hatype, protocol)
        ok = info is None if want is None else (info is not None and want in info)
        print("%-32s %s" % (name, "ok" if ok else "WRONG: %s" % info))
        failures += not ok

    # Direction and exemption decide what offends.
    frame = cases[0][1]
    tally = Tally(exempt=("lo",))
    tally.handle(frame, ("eth9", ETH_P_IP, PACKET_OUTGOING, ARPHRD_ETHER, b""))
    tally.handle(frame, ("eth9", ETH_P_IP, 0, ARPHRD_ETHER, b""))
    tally.handle(frame, ("lo", ETH_P_IP, PACKET_OUTGOING, ARPHRD_ETHER, b""))
    ok = (tally.offending_total == 1 and tally.offending[0]["iface"] == "eth9"
          and len(tally.incoming_rtps) == 1 and tally.counts["eth9"]["out"]["rtps"] == 1)
    print("%-32s %s" % ("tally: out offends, in/lo not",
                        "ok" if ok else "WRONG: %s" % tally.counts))
    failures += not ok

    # Garbage of every length and truncations of real frames: counted, never raised.
    rng = random.Random(20240611)
    tally = Tally()
    frames = [bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 300))) for _ in range(3000)]
    frames += [case[1][:n] for case in cases for n in range(len(case[1]))]
    for data in frames:
        for hatype, protocol in ((ARPHRD_ETHER, 0), (65534, ETH_P_IP), (65534, ETH_P_IPV6),
                                 (ARPHRD_LOOPBACK, 0), (519, 0x1234)):
            tally.handle(data, ("x0", protocol, PACKET_OUTGOING, hatype, b""))
    errors = tally.counts["x0"]["out"]["classifier_errors"]
    print("%-32s %s" % ("%d random/truncated frames" % (5 * len(frames)),
                        "ok" if not errors
                        else "WRONG: %d raised: %s" % (errors, tally.errors[:2])))
    failures += bool(errors)

    # The filter, on the model of the kernel's interpreter (test_detects.sh runs the real one).
    program = _bpf_program(1)
    udp4 = cases[0][1]
    tcp4 = cases[4][1]
    tcp6 = _ether(ETH_P_IPV6, _ipv6("fd00::2", "fd00::9", 6, b"\x00" * 20 + rtps))
    udp6 = cases[7][1]
    arp = _ether(0x0806, b"\x00" * 28)
    for name, frame, ifindex, hatype, want in [
            ("BPF: lo dropped", udp4, 1, ARPHRD_LOOPBACK, 0),
            ("BPF: other loopback-type kept", udp4, 5, ARPHRD_LOOPBACK, SNAPLEN),
            ("BPF: UDPv4 kept", udp4, 2, ARPHRD_ETHER, SNAPLEN),
            ("BPF: UDPv6 kept", udp6, 2, ARPHRD_ETHER, SNAPLEN),
            ("BPF: TCPv4 dropped", tcp4, 2, ARPHRD_ETHER, 0),
            ("BPF: TCPv6 dropped", tcp6, 2, ARPHRD_ETHER, 0),
            ("BPF: ARP kept", arp, 2, ARPHRD_ETHER, SNAPLEN),
            ("BPF: raw IP link kept", cases[9][1], 3, 65534, SNAPLEN)]:
        got = run_bpf(program, frame, ifindex, hatype)
        print("%-32s %s" % (name, "ok" if got == want else "WRONG: returned %d" % got))
        failures += got != want
    print("selftest: %s" % ("PASS" if not failures else "%d FAILED" % failures))
    return 1 if failures else 0
