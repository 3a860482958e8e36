# Sourced by the CLI tests (tests/cli/*.sh), which are run as TEST.sh TRAJSWARM DEPLOY_DIR ...:
# strict mode; $cli and $deploy from the arguments; $py, Debian's Python (it sees matplotlib);
# $tmp, a temporary directory; pids=(), for what a test starts in the background; on exit those
# processes are stopped (tests/support/processes.sh: stop_processes), $tmp is removed and, when the
# test has set dds_test=1, the unused Fast DDS shared-memory segments are cleaned. Also the
# helpers of processes.sh (fail MESSAGE, wait_for_process_log, wait_exit...) and
# expect_usage_error.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/processes.sh"
cli="$1"
deploy="${2:-}"
py=/usr/bin/python3
tmp=$(mktemp -d /tmp/trajswarm_cli_test.XXXXXX)
pids=()
dds_test=0
cli_test_cleanup() {
    stop_processes "${pids[@]}"
    rm -rf "$tmp"
    if [ "$dds_test" = 1 ]; then fastdds shm clean >/dev/null 2>&1 || true; fi
}
trap cli_test_cleanup EXIT

# expect_usage_error ARGS...: `trajswarm ARGS...` exits 2 with a message on stderr (left in
# $tmp/err for the caller to look at).
expect_usage_error() {
    set +e
    "$cli" "$@" >/dev/null 2>"$tmp/err"
    rc=$?
    set -e
    [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2"
    [ -s "$tmp/err" ] || fail "'$*' printed no message"
}
