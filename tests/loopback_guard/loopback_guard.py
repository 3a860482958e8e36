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
import os
import sys

# The guard's modules live in guard/ next to this file; keep the source tree free of __pycache__.
sys.dont_write_bytecode = True

from guard.constants import DEFAULT_MAX_SECONDS  # noqa: E402
from guard.control import cmd_start, cmd_status, cmd_stop  # noqa: E402
from guard.daemon import cmd_daemon  # noqa: E402
from guard.probe import cmd_probe  # noqa: E402
from guard.selftest import cmd_selftest  # noqa: E402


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
