# Sourced by the multi-process shell tests (examples, hostile, LAN): stopping what a test started
# and showing its logs when it fails.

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
