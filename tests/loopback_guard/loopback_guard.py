#!/usr/bin/python3
"""Suite-wide loopback guard: no RTPS traffic leaves this machine on a non-loopback interface.

  loopback_guard.py start --state-dir DIR   start the capture daemon; 0 once it is capturing
  loopback_guard.py stop  --state-dir DIR   stop it, print the verdict; 0 only if clean
  loopback_guard.py status --state-dir DIR  is the daemon of DIR running
  loopback_guard.py selftest                classifier checks on synthetic frames (no traffic)
  loopback_guard.py probe ...               send test datagrams through a tsguard* link to
                                            198.51.100.0/24 (only for test_detects.sh)

The daemon holds one AF_PACKET socket that is bound to no interface, so it sees every interface of
its network namespace, including those created later (no window between a link's creation and a
rescan). An in-kernel BPF filter drops everything of `lo` (too much traffic for the whole suite)
and TCP, and keeps 256 bytes of the rest. Per interface and direction it counts UDP frames whose
payload starts with b"RTPS" and UDP frames to the DDS default multicast groups. `stop` fails on any
such outgoing frame, on kernel drops, on frames it could not classify and when the daemon did not
run the whole time. Exit 77 (ctest: skipped) when raw capture is not permitted (needs root or
CAP_NET_RAW); TRAJSWARM_LOOPBACK_GUARD_SIMULATE_NO_CAPTURE=1 simulates that, for testing.
Standard library only.
"""

import argparse
import ctypes
import errno
import fcntl
import ipaddress
import json
import os
import random
import select
import signal
import socket
import struct
import subprocess
import sys
import time
import traceback

SKIP_CODE = 77
SIMULATE_ENV = "TRAJSWARM_LOOPBACK_GUARD_SIMULATE_NO_CAPTURE"

ETH_P_ALL = 0x0003
ETH_P_IP = 0x0800
ETH_P_IPV6 = 0x86DD
VLAN_ETHERTYPES = (0x8100, 0x88A8)
ARPHRD_ETHER = 1
ARPHRD_LOOPBACK = 772
# Link types whose frames start with an Ethernet header (lo uses one too).
ETHERNET_LIKE = (ARPHRD_ETHER, ARPHRD_LOOPBACK)
PACKET_OUTGOING = 4
SOL_PACKET = 263
PACKET_STATISTICS = 6
SO_ATTACH_FILTER = 26
SO_RCVBUFFORCE = 33
IPPROTO_TCP = 6
IPPROTO_UDP = 17

RTPS_MAGIC = b"RTPS"
# Fast DDS default discovery multicast groups (UDPv4 and UDPv6 transports).
DDS_MULTICAST_GROUPS = ("239.255.0.1", "ff1e::ffff:efff:1")
SNAPLEN = 256
SCAN_SECONDS = 0.2
DEFAULT_MAX_SECONDS = 7200
READY_TIMEOUT_SECONDS = 15
STOP_TIMEOUT_SECONDS = 20
MAX_RECORDED_FRAMES = 20
CONTROL_TIMEOUT_SECONDS = 2.0

# The only network probe() may talk to (TEST-NET-2, RFC 5737), through our own links only.
PROBE_NETWORK = ipaddress.ip_network("198.51.100.0/24")
PROBE_LINK_PREFIX = "tsguard"

SCRIPT = os.path.realpath(__file__)


class CaptureNotPermitted(Exception):
    """Raw capture is impossible here (no root / CAP_NET_RAW, or no AF_PACKET): a skip."""


# --- classification (pure functions: selftest covers them) -------------------------------------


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


# --- capture sockets ---------------------------------------------------------------------------


def _bpf_program(exclude_ifindex):
    """Classic BPF: drop frames of interface exclude_ifindex (0: none) and TCP over IPv4/IPv6 on
    Ethernet-like links; keep SNAPLEN bytes of everything else."""
    ad_ifindex, ad_hatype = 0xFFFFF000 + 8, 0xFFFFF000 + 28  # SKF_AD_OFF + SKF_AD_IFINDEX/HATYPE
    ld_w, ld_h, ld_b, jeq, ret = 0x20, 0x28, 0x30, 0x15, 0x06
    # (code, jt, jf, k); a jump goes to the instruction at index + 1 + offset.
    return [
        (ld_w, 0, 0, ad_ifindex),  # 0
        (jeq, 11, 0, exclude_ifindex),  # 1: the excluded interface -> 13 drop
        (ld_w, 0, 0, ad_hatype),  # 2
        (jeq, 1, 0, ARPHRD_ETHER),  # 3: -> 5
        (jeq, 0, 7, ARPHRD_LOOPBACK),  # 4: -> 5, other link types -> 12 accept
        (ld_h, 0, 0, 12),  # 5: ethertype
        (jeq, 0, 2, ETH_P_IP),  # 6: -> 7, else -> 9
        (ld_b, 0, 0, 23),  # 7: IPv4 protocol
        (jeq, 4, 3, IPPROTO_TCP),  # 8: TCP -> 13 drop, else -> 12 accept
        (jeq, 0, 2, ETH_P_IPV6),  # 9: -> 10, else -> 12 accept
        (ld_b, 0, 0, 20),  # 10: IPv6 next header (TCP behind extension headers passes: harmless)
        (jeq, 1, 0, IPPROTO_TCP),  # 11: TCP -> 13 drop, else -> 12 accept
        (ret, 0, 0, SNAPLEN),  # 12: accept
        (ret, 0, 0, 0),  # 13: drop
    ]


def run_bpf(program, frame, ifindex, hatype):
    """A model of the kernel's classic-BPF interpreter for the instructions above (selftest)."""
    pc, acc = 0, 0
    while True:
        code, jt, jf, k = program[pc]
        if code == 0x06:
            return k
        if code == 0x20 and k >= 0xFFFFF000:
            acc = {0xFFFFF000 + 8: ifindex, 0xFFFFF000 + 28: hatype}[k]
        elif code in (0x28, 0x30):
            size = 2 if code == 0x28 else 1
            if k + size > len(frame):
                return 0  # the kernel aborts the filter (drop) on a load past the end
            acc = int.from_bytes(frame[k : k + size], "big")
        elif code == 0x15:
            pc += jt if acc == k else jf
        else:
            raise ValueError("instruction %r not modelled" % (program[pc],))
        pc += 1


def _attach_filter(sock, program):
    raw = b"".join(struct.pack("HBBI", *insn) for insn in program)
    buffer = ctypes.create_string_buffer(raw, len(raw))
    fprog = struct.pack("HP", len(program), ctypes.addressof(buffer))  # struct sock_fprog
    sock.setsockopt(socket.SOL_SOCKET, SO_ATTACH_FILTER, fprog)


def open_capture_socket(bind_ifname=None, exclude_ifindex=0):
    """An ETH_P_ALL raw packet socket with the filter; bound to bind_ifname if given."""
    if os.environ.get(SIMULATE_ENV) == "1":
        raise CaptureNotPermitted("simulated by %s=1" % SIMULATE_ENV)
    try:
        sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    except PermissionError as error:
        raise CaptureNotPermitted("raw packet sockets need root or CAP_NET_RAW (uid %d): %s"
                                  % (os.getuid(), error))
    except OSError as error:
        if error.errno != errno.EAFNOSUPPORT:
            raise
        raise CaptureNotPermitted("AF_PACKET is not available here: %s" % error)
    try:
        _attach_filter(sock, _bpf_program(exclude_ifindex))
        try:
            sock.setsockopt(socket.SOL_SOCKET, SO_RCVBUFFORCE, 8 << 20)
        except OSError:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        if bind_ifname:
            sock.bind((bind_ifname, ETH_P_ALL))
        sock.setblocking(False)
    except BaseException:
        sock.close()
        raise
    return sock


def read_packet_statistics(sock):
    """(packets, drops) since the last call (the kernel resets them on each read)."""
    return struct.unpack("II", sock.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8))


def drain(sock, tally, buffer, view, limit=100000, skip_ifname=None):
    """Hand every queued frame to tally; returns how many were read."""
    read = 0
    while read < limit:
        try:
            length, address = sock.recvfrom_into(buffer, SNAPLEN)
        except (BlockingIOError, InterruptedError):
            break
        read += 1
        if skip_ifname is not None and address[0] == skip_ifname:
            continue
        tally.handle(view[: min(length, SNAPLEN)], address)
    return read


# --- interfaces --------------------------------------------------------------------------------


def _tx_counters():
    """{name: (tx_packets, tx_bytes)} from /proc/net/dev, which (unlike /sys/class/net, a view of
    the namespace that mounted sysfs) always shows the caller's network namespace."""
    counters = {}
    with open("/proc/net/dev") as f:
        for line in f.readlines()[2:]:
            name, _, fields = line.partition(":")
            fields = fields.split()
            counters[name.strip()] = (int(fields[9]), int(fields[8]))
    return counters


def _link_type(name):
    """ARPHRD_* of an interface (SIOCGIFHWADDR's sa_family); -1 if it is gone."""
    request = struct.pack("16sH14s", name.encode()[:15], 0, b"")
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        return struct.unpack_from("16sH", fcntl.ioctl(probe, 0x8927, request))[1]
    except OSError:
        return -1
    finally:
        probe.close()


def scan_interfaces(known):
    """Updates known {ifindex: info} with the non-loopback interfaces present now."""
    counters = _tx_counters()
    present = set()
    for index, name in socket.if_nameindex():
        if name == "lo" or name not in counters:
            continue  # lo, or gone (e.g. moved to another namespace) since the listing
        present.add(index)
        info = known.get(index)
        if info is None or info["name"] != name:
            info = known[index] = {"name": name, "link_type": _link_type(name),
                                   "first_seen": time.time(), "tx_first": counters[name]}
        info["tx_last"] = counters[name]
        info["gone"] = False
    for index, info in known.items():
        if index not in present:
            info["gone"] = True
    return known


# --- the daemon --------------------------------------------------------------------------------


class Daemon:
    def __init__(self, state_dir, max_seconds):
        self.state_dir = state_dir
        self.max_seconds = max_seconds
        self.tally = Tally(exempt=("lo",))
        self.interfaces = {}
        self.kernel_packets = 0
        self.kernel_drops = 0
        self.stop_requested = False
        self.max_loop_gap = 0.0
        self.recv_errors = []
        self.buffer = bytearray(SNAPLEN)
        self.view = memoryview(self.buffer)
        self.started_wall = time.time()

    def open(self):
        self.lo_index = socket.if_nametoindex("lo")
        self.sock = open_capture_socket(exclude_ifindex=self.lo_index)
        # Frames queued between socket() and the filter: keep all but lo's.
        drain(self.sock, self.tally, self.buffer, self.view, skip_ifname="lo")
        scan_interfaces(self.interfaces)
        self._statistics()

    def positive_control(self):
        """An RTPS datagram to 127.0.0.1 must be seen, by the same capture and classification code,
        on a socket bound to lo (the suite-wide socket excludes lo)."""
        control = open_capture_socket(bind_ifname="lo")
        receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            receiver.bind(("127.0.0.1", 0))
            port = receiver.getsockname()[1]
            sender.bind(("127.0.0.1", 0))
            nonce = os.urandom(8).hex().encode()
            payload = RTPS_MAGIC + b"\x02\x03trajswarm-loopback-guard-control-" + nonce
            try:
                sender.sendto(payload, ("127.0.0.1", port))
            except OSError as error:
                raise RuntimeError("positive control: cannot send to 127.0.0.1 (is lo up?): %s"
                                   % error)
            receiver.settimeout(CONTROL_TIMEOUT_SECONDS)
            if receiver.recv(2048) != payload:
                raise RuntimeError("positive control: the datagram to 127.0.0.1 came back altered")
            tally = Tally()
            buffer = bytearray(SNAPLEN)
            deadline = time.monotonic() + CONTROL_TIMEOUT_SECONDS
            seen = []
            while time.monotonic() < deadline and not seen:
                select.select([control], [], [], 0.05)
                drain(control, tally, buffer, memoryview(buffer))
                seen = [f for f in tally.offending
                        if f["iface"] == "lo" and f["dport"] == port and f["dst"] == "127.0.0.1"]
            if not seen:
                raise RuntimeError("positive control: an outgoing RTPS datagram to 127.0.0.1:%d "
                                   "was not seen on lo (counts %s)" % (port, tally.counts))
        finally:
            control.close()
            receiver.close()
            sender.close()
        # The suite-wide socket must not have seen it: its filter excludes lo.
        drain(self.sock, self.tally, self.buffer, self.view)
        if "lo" in self.tally.counts:
            raise RuntimeError("the loopback filter let lo frames through: %s"
                               % self.tally.counts["lo"])
        return {"port": port, "frames_seen_on_lo": tally.counts["lo"]}

    def _statistics(self):
        packets, drops = read_packet_statistics(self.sock)
        self.kernel_packets += packets
        self.kernel_drops += drops

    def run(self):
        """Capture until SIGTERM (returns None) or the self-timeout (returns the reason)."""
        deadline = time.monotonic() + self.max_seconds
        poller = select.poll()
        poller.register(self.sock, select.POLLIN | select.POLLERR)
        last = next_scan = time.monotonic()
        exit_reason = None
        while not self.stop_requested:
            now = time.monotonic()
            self.max_loop_gap = max(self.max_loop_gap, now - last)
            last = now
            if now >= deadline:
                exit_reason = ("self-timeout: no stop within %d s, so the daemon exited on its own"
                               % self.max_seconds)
                break
            if now >= next_scan:
                scan_interfaces(self.interfaces)
                self._statistics()
                next_scan = now + SCAN_SECONDS
            try:
                if poller.poll(SCAN_SECONDS * 1000):
                    drain(self.sock, self.tally, self.buffer, self.view, limit=10000)
            except OSError as error:  # e.g. ENETDOWN reported on the socket: note and go on
                if len(self.recv_errors) < MAX_RECORDED_FRAMES:
                    self.recv_errors.append(repr(error))
                if len(self.recv_errors) >= MAX_RECORDED_FRAMES:
                    exit_reason = "too many socket errors: %s" % self.recv_errors[-3:]
                    break
                time.sleep(0.01)
        # Frames queued until now (also those sent just before stop) still count.
        drain(self.sock, self.tally, self.buffer, self.view)
        scan_interfaces(self.interfaces)
        self._statistics()
        return exit_reason

    def report(self, exit_reason):
        interfaces = {}
        for index, info in sorted(self.interfaces.items()):
            key = info["name"]
            if key in interfaces:  # a name reused by a later interface
                key = "%s#%d" % (key, index)
            interfaces[key] = {
                "ifindex": index, "link_type": info["link_type"], "gone": info["gone"],
                "appeared_after_start": info["first_seen"] > self.started_wall + 0.5,
                "tx_packets_delta": info["tx_last"][0] - info["tx_first"][0],
                "tx_bytes_delta": info["tx_last"][1] - info["tx_first"][1]}
        return {
            "pid": os.getpid(), "exit_reason": exit_reason,
            "seconds": round(time.time() - self.started_wall, 1),
            "counts": self.tally.counts, "link_types": self.tally.link_types,
            "offending_total": self.tally.offending_total, "offending": self.tally.offending,
            "incoming_rtps": self.tally.incoming_rtps, "unparsed": self.tally.unparsed,
            "classifier_errors": self.tally.errors, "socket_errors": self.recv_errors,
            "kernel": {"packets": self.kernel_packets, "drops": self.kernel_drops},
            "max_loop_gap_seconds": round(self.max_loop_gap, 3),
            "interfaces": interfaces}


def _write_json(path, value):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(value, f, indent=1, sort_keys=True)
    os.replace(tmp, path)


def _paths(state_dir):
    return {k: os.path.join(state_dir, v) for k, v in (
        ("pid", "daemon.pid"), ("state", "state.json"), ("report", "report.json"),
        ("log", "daemon.log"))}


def cmd_daemon(args):
    paths = _paths(args.state_dir)
    daemon = Daemon(args.state_dir, args.max_seconds)

    def tell_start(answer):
        # One JSON line to `start`, which waits for it; closing the pipe lets it go.
        with os.fdopen(args.ready_fd, "w") as ready:
            ready.write(json.dumps(answer) + "\n")

    def on_signal(signum, frame):
        daemon.stop_requested = True

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        daemon.open()
        control = daemon.positive_control()
    except CaptureNotPermitted as error:
        tell_start({"skip": str(error)})
        return SKIP_CODE
    except Exception as error:
        traceback.print_exc()
        tell_start({"error": str(error)})
        return 1
    with open(paths["pid"], "w") as f:
        f.write("%d %s\n" % (os.getpid(), _process_start_time(os.getpid())))
    tell_start({"ok": True, "control": control,
                "interfaces": ["%s (link type %d)" % (i["name"], i["link_type"])
                               for i in daemon.interfaces.values()]})
    print("capturing since %s" % time.strftime("%Y-%m-%d %H:%M:%S"), flush=True)
    try:
        exit_reason = daemon.run()
    except Exception:
        exit_reason = "crashed: " + traceback.format_exc()
        print(exit_reason, flush=True)
    _write_json(paths["report"], daemon.report(exit_reason))
    print("report written (exit reason: %s)" % exit_reason, flush=True)
    return 0 if exit_reason is None else 1


# --- start / stop ------------------------------------------------------------------------------


def _process_start_time(pid):
    """Field 22 of /proc/PID/stat: tells a PID's process apart from a later one with that PID."""
    with open("/proc/%d/stat" % pid) as f:
        return f.read().rsplit(")", 1)[1].split()[19]


def _our_daemon(pid, start_time, state_dir):
    """True if pid is alive (not a zombie) and is this state dir's daemon."""
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            argv = f.read().split(b"\0")
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return False
    if fields[0] in ("Z", "X") or fields[19] != start_time:
        return False
    argv = [a.decode(errors="replace") for a in argv]
    return (any(os.path.basename(a) == os.path.basename(SCRIPT) for a in argv) and "_daemon" in argv
            and state_dir in argv)


def _read_pid_file(paths):
    try:
        with open(paths["pid"]) as f:
            pid, start_time = f.read().split()
        return int(pid), start_time
    except (OSError, ValueError):
        return None, None


def _terminate(pid, start_time, state_dir, timeout):
    """SIGTERM, then SIGKILL after timeout; True if it exited after SIGTERM."""
    os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not _our_daemon(pid, start_time, state_dir):
            return True
        time.sleep(0.05)
    if _our_daemon(pid, start_time, state_dir):
        os.kill(pid, signal.SIGKILL)
    return False


def _log_tail(paths, lines=15):
    try:
        with open(paths["log"], errors="replace") as f:
            return "".join(f.readlines()[-lines:]).rstrip()
    except OSError:
        return "(no log)"


def cmd_start(args):
    state_dir = args.state_dir
    os.makedirs(state_dir, exist_ok=True)
    paths = _paths(state_dir)
    # A daemon left by an interrupted run of this state dir: stop it, start afresh.
    pid, start_time = _read_pid_file(paths)
    if pid is not None and _our_daemon(pid, start_time, state_dir):
        print("stopping the daemon of an earlier run (pid %d)" % pid)
        _terminate(pid, start_time, state_dir, 5)
    for key in ("pid", "state", "report"):
        if os.path.exists(paths[key]):
            os.remove(paths[key])

    read_end, write_end = os.pipe()
    with open(paths["log"], "w") as log:
        # Own session, no inherited pipes: ctest does not wait for the daemon, and a terminal's
        # SIGINT does not reach it.
        daemon = subprocess.Popen(
            [sys.executable, SCRIPT, "_daemon", "--state-dir", state_dir,
             "--max-seconds", str(args.max_seconds), "--ready-fd", str(write_end)],
            stdin=subprocess.DEVNULL, stdout=log, stderr=log, cwd="/", close_fds=True,
            pass_fds=(write_end,), start_new_session=True)
    os.close(write_end)
    message = b""
    deadline = time.monotonic() + READY_TIMEOUT_SECONDS
    with os.fdopen(read_end, "rb") as ready:
        while b"\n" not in message and time.monotonic() < deadline:
            if select.select([ready], [], [], 0.1)[0]:
                chunk = os.read(ready.fileno(), 4096)
                if not chunk:
                    break  # the daemon exited (or closed the pipe) without a word
                message += chunk
    try:
        answer = json.loads(message.decode(errors="replace").splitlines()[0])
    except (ValueError, IndexError):
        answer = {"error": "the daemon gave no ready message within %d s; its log:\n%s"
                  % (READY_TIMEOUT_SECONDS, _log_tail(paths))}
    if "skip" in answer:
        _write_json(paths["state"], {"status": "skipped", "reason": answer["skip"]})
        print("SKIPPED: loopback guard cannot capture: %s" % answer["skip"])
        return SKIP_CODE
    if not answer.get("ok"):
        if daemon.poll() is None:
            daemon.kill()
        _write_json(paths["state"], {"status": "failed", "reason": answer["error"]})
        print("FAIL: loopback guard did not start: %s" % answer["error"])
        return 1
    pid, start_time = _read_pid_file(paths)
    _write_json(paths["state"], {"status": "running", "pid": pid, "start_time": start_time,
                                 "started": time.time(), "control": answer["control"]})
    print("loopback guard capturing (pid %d, state %s): every interface of this network namespace "
          "except lo, now %s; positive control seen on lo (RTPS datagram to 127.0.0.1:%d)"
          % (pid, state_dir, ", ".join(answer["interfaces"]) or "none", answer["control"]["port"]))
    return 0


def _summary(report, alive_at_stop, stopped_cleanly):
    """(problems, lines) for a report."""
    problems, lines = [], []
    lines.append("loopback guard: %.1f s of capture (daemon pid %d)" % (report["seconds"],
                                                                      report["pid"]))
    for ifname in sorted(report["counts"]):
        c = report["counts"][ifname]
        lines.append("  %-12s out: %d RTPS, %d DDS-multicast (%d UDP, %d frames)   in: %d RTPS, "
                     "%d DDS-multicast (%d UDP, %d frames)"
                     % (ifname, c["out"]["rtps"], c["out"]["dds_multicast"], c["out"]["udp"],
                        c["out"]["frames"], c["in"]["rtps"], c["in"]["dds_multicast"],
                        c["in"]["udp"], c["in"]["frames"]))
    if not report["counts"]:
        lines.append("  no frame passed the filter (non-loopback, non-TCP) on any interface")
    tx = ", ".join("%s +%d packets +%d bytes%s" % (name, i["tx_packets_delta"], i["tx_bytes_delta"],
                                                  " (gone)" if i["gone"] else "")
                   for name, i in sorted(report["interfaces"].items()))
    other_types = ["%s (link type %d)" % (name, i["link_type"])
                   for name, i in sorted(report["interfaces"].items())
                   if i["link_type"] != ARPHRD_ETHER]
    if other_types:
        lines.append("  note: non-Ethernet links (IP expected at once, or an Ethernet header for "
                     "loopback types): %s" % ", ".join(other_types))
    lines.append("  tx counters (information only, include unrelated traffic): %s" % (tx or "none"))
    lines.append("  kernel: %d frames passed the filter, %d dropped"
                 % (report["kernel"]["packets"], report["kernel"]["drops"]))
    if report["incoming_rtps"]:
        lines.append("  incoming RTPS/DDS-multicast (not ours to judge), first: %s"
                     % _frame_text(report["incoming_rtps"][0]))
    if report["offending_total"]:
        by_link = {}
        for ifname, c in report["counts"].items():
            if ifname != "lo" and (c["out"]["rtps"] or c["out"]["dds_multicast"]):
                by_link[ifname] = c["out"]["rtps"] + c["out"]["dds_multicast"]
        problems.append("%d outgoing RTPS/DDS-multicast frames on non-loopback interfaces (%s)"
                        % (report["offending_total"],
                           ", ".join("%s: %d" % kv for kv in sorted(by_link.items()))))
        for frame in report["offending"]:
            lines.append("  LEAK %s" % _frame_text(frame))
    if not alive_at_stop:
        problems.append("the daemon was not running at stop: the capture did not cover the whole "
                        "run" + (" (%s)" % report["exit_reason"].strip().splitlines()[-1]
                                 if report.get("exit_reason") else ""))
    elif report.get("exit_reason"):
        problems.append("the daemon ended with: %s" % report["exit_reason"])
    if not stopped_cleanly:
        problems.append("the daemon did not stop on SIGTERM within %d s" % STOP_TIMEOUT_SECONDS)
    if report["kernel"]["drops"]:
        problems.append("the kernel dropped %d captured frames: the capture is incomplete"
                        % report["kernel"]["drops"])
    errors = sum(c[d]["classifier_errors"] for c in report["counts"].values()
                 for d in ("in", "out"))
    if errors:
        problems.append("%d frames could not be classified (first: %s)"
                        % (errors, report["classifier_errors"][:1]))
    if "lo" in report["counts"]:
        problems.append("frames of lo reached the suite-wide socket: its filter is not working")
    unparsed_out = sum(c["out"]["unparsed"] for c in report["counts"].values())
    if unparsed_out:
        lines.append("  warning: %d outgoing IP frames could not be parsed (link types %s), "
                     "first: %s" % (unparsed_out, report["link_types"], report["unparsed"][:1]))
    if report["max_loop_gap_seconds"] > 5:
        lines.append("  warning: the capture loop stalled for %.1f s (drops would show above)"
                     % report["max_loop_gap_seconds"])
    return problems, lines


def _frame_text(frame):
    def endpoint(address, port):
        return ("[%s]:%s" if frame["l3"] == "ipv6" else "%s:%s") % (address, port)
    return "%s %s %s: %s -> %s (%s bytes, t=%.1f s)" % (
        frame["iface"], frame["direction"], frame["kind"], endpoint(frame["src"], frame["sport"]),
        endpoint(frame["dst"], frame["dport"]), frame["ip_length"], frame["t"])


def cmd_stop(args):
    state_dir = args.state_dir
    paths = _paths(state_dir)
    try:
        with open(paths["state"]) as f:
            state = json.load(f)
    except (OSError, ValueError):
        print("FAIL: no loopback guard state in %s: loopback_guard_start did not run" % state_dir)
        return 1
    if state["status"] == "skipped":
        print("SKIPPED: loopback guard could not capture: %s" % state["reason"])
        return SKIP_CODE
    if state["status"] == "failed":
        print("FAIL: loopback guard did not start: %s" % state["reason"])
        return 1
    alive_at_stop = state.get("alive_at_stop")
    stopped_cleanly = state.get("stopped_cleanly", True)
    if state["status"] == "running":
        pid, start_time = state["pid"], state["start_time"]
        alive_at_stop = _our_daemon(pid, start_time, state_dir)
        if alive_at_stop:
            stopped_cleanly = _terminate(pid, start_time, state_dir, STOP_TIMEOUT_SECONDS)
        state.update(status="stopped", alive_at_stop=alive_at_stop,
                     stopped_cleanly=stopped_cleanly)
        _write_json(paths["state"], state)
    else:
        print("(already stopped; the verdict again)")
    try:
        with open(paths["report"]) as f:
            report = json.load(f)
    except (OSError, ValueError):
        print("FAIL: the loopback guard daemon (pid %d) %s and left no report; its log:\n%s"
              % (state["pid"], "died" if not alive_at_stop else "wrote no report",
                 _log_tail(paths)))
        return 1
    problems, lines = _summary(report, alive_at_stop, stopped_cleanly)
    print("\n".join(lines))
    print("report: %s" % paths["report"])
    if problems:
        for problem in problems:
            print("FAIL: %s" % problem)
        return 1
    print("PASS: no RTPS or DDS-multicast frame left on a non-loopback interface, and the capture "
          "ran the whole time without drops")
    return 0


def cmd_status(args):
    paths = _paths(args.state_dir)
    pid, start_time = _read_pid_file(paths)
    if pid is not None and _our_daemon(pid, start_time, args.state_dir):
        print("running (pid %d)" % pid)
        return 0
    print("not running")
    return 1


# --- the probe for test_detects.sh -------------------------------------------------------------


def cmd_probe(args):
    """Datagrams from --source to --dest through --iface, both in 198.51.100.0/24 and the link one
    of ours (tsguard*): never anything else."""
    source, dest = ipaddress.ip_address(args.source), ipaddress.ip_address(args.dest)
    if source not in PROBE_NETWORK or dest not in PROBE_NETWORK:
        print("refused: probe addresses must be in %s" % PROBE_NETWORK)
        return 2
    if not args.iface.startswith(PROBE_LINK_PREFIX):
        print("refused: probe link must be one of ours (%s*), not %s" % (PROBE_LINK_PREFIX,
                                                                       args.iface))
        return 2
    # Only in a namespace holding nothing but lo and our links (test_detects.sh makes one with
    # unshare --net): a real interface there means this is not that namespace.
    foreign = [name for _, name in socket.if_nameindex()
               if name != "lo" and not name.startswith(PROBE_LINK_PREFIX)]
    if foreign:
        print("refused: this network namespace has other interfaces (%s); probe runs only in a "
              "private one with nothing but lo and %s* links" % (", ".join(foreign),
                                                                PROBE_LINK_PREFIX))
        return 2
    payload = (RTPS_MAGIC if args.kind == "rtps" else b"XRTP") + b"\x02\x03trajswarm-guard-probe"
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        # Bound to the link: the kernel cannot route it anywhere else.
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_BINDTODEVICE, args.iface.encode())
        sock.bind((str(source), 0))
        for _ in range(args.count):
            sock.sendto(payload, (str(dest), args.port))
    finally:
        sock.close()
    print("sent %d %s datagrams %s -> %s:%d via %s" % (args.count, args.kind, source, dest,
                                                     args.port, args.iface))
    return 0


# --- selftest ----------------------------------------------------------------------------------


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


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("start", "stop", "status", "_daemon"):
        p = sub.add_parser(name)
        p.add_argument("--state-dir", required=True)
        if name in ("start", "_daemon"):
            p.add_argument("--max-seconds", type=int, default=DEFAULT_MAX_SECONDS,
                           help="the daemon exits on its own after this (default %(default)s)")
        if name == "_daemon":
            p.add_argument("--ready-fd", type=int, required=True)
    sub.add_parser("selftest")
    p = sub.add_parser("probe")
    p.add_argument("--iface", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--dest", required=True)
    p.add_argument("--port", type=int, default=7411)
    p.add_argument("--count", type=int, default=1)
    p.add_argument("--kind", choices=("rtps", "plain"), default="rtps")
    args = parser.parse_args()
    if hasattr(args, "state_dir"):
        args.state_dir = os.path.realpath(args.state_dir)
    handler = {"start": cmd_start, "stop": cmd_stop, "status": cmd_status, "_daemon": cmd_daemon,
               "selftest": cmd_selftest, "probe": cmd_probe}[args.command]
    return handler(args)


if __name__ == "__main__":
    sys.exit(main())
