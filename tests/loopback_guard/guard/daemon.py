"""The capture daemon: one socket for every interface but lo, a positive control on lo, a report."""

import json
import os
import select
import signal
import socket
import time
import traceback

from .capture import drain, open_capture_socket, read_packet_statistics, scan_interfaces
from .constants import (
    CONTROL_TIMEOUT_SECONDS, MAX_RECORDED_FRAMES, RTPS_MAGIC, SCAN_SECONDS, SKIP_CODE, SNAPLEN,
    CaptureNotPermitted)
from .frames import Tally
from .state import _paths, _process_start_time, _write_json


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
