"""start, stop and status: the daemon's life as ctest's fixture sees it, and the verdict."""

import json
import os
import select
import subprocess
import sys
import time

from .constants import ARPHRD_ETHER, READY_TIMEOUT_SECONDS, SKIP_CODE, STOP_TIMEOUT_SECONDS
from .state import (
    SCRIPT, _log_tail, _our_daemon, _paths, _read_pid_file, _terminate, _write_json)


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
