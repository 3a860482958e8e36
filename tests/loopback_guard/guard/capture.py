"""The capture sockets (with their BPF filter) and the interfaces of this network namespace."""

import ctypes
import errno
import fcntl
import os
import socket
import struct
import time

from .constants import (
    ARPHRD_ETHER, ARPHRD_LOOPBACK, ETH_P_ALL, ETH_P_IP, ETH_P_IPV6, IPPROTO_TCP, PACKET_STATISTICS,
    SIMULATE_ENV, SNAPLEN, SO_ATTACH_FILTER, SO_RCVBUFFORCE, SOL_PACKET, CaptureNotPermitted)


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
