"""The state directory's files and the daemon's process, shared by the daemon and start/stop."""

import json
import os
import signal
import time


# The command the daemon runs as (its argv tells our daemon apart from another process).
SCRIPT = os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))),
                      "loopback_guard.py")


def _write_json(path, value):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(value, f, indent=1, sort_keys=True)
    os.replace(tmp, path)


def _paths(state_dir):
    return {k: os.path.join(state_dir, v) for k, v in (
        ("pid", "daemon.pid"), ("state", "state.json"), ("report", "report.json"),
        ("log", "daemon.log"))}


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
