# Sourced by the multi-process shell tests (examples, hostile, security, LAN, loopback guard, the
# DDS CLI tests): failing and skipping, starting and stopping what a test started, waiting for a
# process to log a line, showing the logs when a test fails.

# fail MESSAGE: "FAIL: MESSAGE" ("FAIL (LABEL): ..." when $fail_label is set) on stderr, exit 1.
fail() {
    echo "FAIL${fail_label:+ ($fail_label)}: $*" >&2
    exit 1
}
# skip MESSAGE: exit 77, which ctest reports as skipped (SKIP_RETURN_CODE).
skip_code=77
skip() {
    echo "SKIPPED: $*"
    exit "$skip_code"
}

# Milliseconds since the epoch, and the seconds (one decimal) since such a time.
now_ms() { date +%s%3N; }
seconds_since() { awk -v t0="$1" -v t1="$(now_ms)" 'BEGIN { printf "%.1f", (t1 - t0) / 1000 }'; }

# stop_processes PID...: SIGTERM to each, up to 10 s for all to end, then SIGKILL; reaps them.
stop_processes() {
    local pid
    for pid in "$@"; do kill -TERM "$pid" 2>/dev/null || true; done
    for _ in $(seq 100); do
        local left=0
        for pid in "$@"; do kill -0 "$pid" 2>/dev/null && left=1; done
        [ "$left" = 0 ] && break
        sleep 0.1
    done
    for pid in "$@"; do kill -KILL "$pid" 2>/dev/null || true; done
    for pid in "$@"; do wait "$pid" 2>/dev/null || true; done
}

# forget_pid PID: takes PID, which the test has stopped and reaped itself, out of pids (so that the
# cleanup never signals a process that may have taken its number since).
forget_pid() {
    local kept=() pid
    for pid in "${pids[@]}"; do [ "$pid" = "$1" ] || kept+=("$pid"); done
    pids=("${kept[@]}")
}

# show_logs LINES FILE...: the last LINES lines of each existing FILE, on stderr.
show_logs() {
    local lines="$1" log
    shift
    for log in "$@"; do
        [ -e "$log" ] || continue
        echo "---- $(basename "$log") (last $lines lines)" >&2
        tail -n "$lines" "$log" >&2
    done
}

# start_process_test PREFIX LOG_LINES [DOMAIN]: the frame of a test that starts DDS processes.
# Sets $py (Debian's Python), $tmp (a new /tmp/PREFIX.XXXXXX) and pids=() (append what you start
# in the background). On exit: process_test_teardown if the test defines one (what only the test
# knows how to stop or remove, e.g. its network namespaces), every PID in pids stopped, the
# shared-memory segments a killed process may leave removed (of DOMAIN with
# deploy/dds/clean_shm.sh, which needs $deploy; all unused ones without DOMAIN), the last
# LOG_LINES lines of $tmp/*.log and $tmp/*.out shown if the test failed (not if it skipped), $tmp
# removed. INT and TERM exit 130 through that cleanup. Nothing may steer the processes to another
# profile or to discovery servers: those variables are unset.
start_process_test() {
    process_test_log_lines="$2"
    process_test_domain="${3:-}"
    py=/usr/bin/python3
    tmp="$(mktemp -d "/tmp/$1.XXXXXX")"
    pids=()
    trap process_test_cleanup EXIT
    trap 'exit 130' INT TERM
    unset TRAJSWARM_DDS_PROFILE ROS_DISCOVERY_SERVER FASTRTPS_DEFAULT_PROFILES_FILE
}
process_test_cleanup() {
    local status=$?
    trap - EXIT
    trap '' INT TERM  # a second signal must not cut the cleanup short
    if declare -F process_test_teardown >/dev/null; then
        process_test_teardown || true
    fi
    stop_processes "${pids[@]}"
    if [ -n "$process_test_domain" ]; then
        bash "$deploy/dds/clean_shm.sh" "$process_test_domain" >/dev/null 2>&1 || true
    else
        fastdds shm clean >/dev/null 2>&1 || true
    fi
    if [ "$status" != 0 ] && [ "$status" != "$skip_code" ]; then
        show_logs "$process_test_log_lines" "$tmp"/*.log "$tmp"/*.out
    fi
    rm -rf "$tmp"
    exit "$status"
}

# wait_for_log LOG PATTERN SECONDS: until LOG has a line matching PATTERN; fails after SECONDS.
wait_for_log() {
    for _ in $(seq $(($3 * 10))); do
        grep -q "$2" "$1" 2>/dev/null && return 0
        sleep 0.1
    done
    fail "no '$2' in $(basename "$1") within $3 s"
}

# wait_for_count LOG PATTERN COUNT MESSAGE: up to 30 s until COUNT lines of LOG match PATTERN
# (e.g. every worker joined); fails with "a process exited early" if one of pids ends first, with
# MESSAGE if the time passes.
wait_for_count() {
    local pid
    for _ in $(seq 300); do
        [ "$(grep -c "$2" "$1")" -ge "$3" ] && return 0
        for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null || fail "a process exited early"; done
        sleep 0.1
    done
    [ "$(grep -c "$2" "$1")" -ge "$3" ] || fail "$4"
}

# wait_for_process_log LOG PATTERN PID WHAT: up to 30 s until LOG has a line matching PATTERN;
# fails (showing LOG) if PID ends first or the time passes. WHAT names the process.
wait_for_process_log() {
    for _ in $(seq 300); do
        grep -qs "$2" "$1" && return 0
        kill -0 "$3" 2>/dev/null || fail "$4 exited: $(cat "$1")"
        sleep 0.1
    done
    fail "$4 did not log '$2' within 30 s: $(cat "$1")"
}

# wait_exit PID WHAT: up to 20 s for PID, which was told to stop, to end; sets rc to its status.
wait_exit() {
    for _ in $(seq 200); do
        kill -0 "$1" 2>/dev/null || break
        sleep 0.1
    done
    kill -0 "$1" 2>/dev/null && fail "$2 still runs 20 s after it was told to stop"
    rc=0
    wait "$1" || rc=$?
}
