#!/usr/bin/env bash
# Never lose work, distributed (issue 17): a `plan` through a coordinator, started in the
# background and sent SIGINT 2 s after its request runs, cancels the request on the coordinator
# and writes the best so far: exit 4, result.json "stop_reason": "interrupted", trajectory.csv,
# and a cost equal, bit for bit, to the last best trajectory `watch` received from the
# coordinator. A cancel from another client, --timeout and --max-wall-seconds do the same with
# their own stop reasons. The plan prints its request id first; `watch` in the background stops
# on SIGINT. DDS domain 213 (no other test uses it).
# Usage: test_plan_interrupt_dds_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
dds_test=1
export TRAJSWARM_DOMAIN=213
scenario="$deploy/scenarios/two_obstacles.yaml"
long=(--scenario "$scenario" --algorithm pso --seed 4 --max-evaluations 5000000)


"$cli" coordinator --state-dir "$tmp/state" 2>"$tmp/coordinator.log" &
pids+=($!); wait_for_process_log "$tmp/coordinator.log" "coordinator serving" "${pids[-1]}" coordinator
"$cli" worker --threads 1 --name interrupt 2>"$tmp/worker.log" &
pids+=($!); wait_for_process_log "$tmp/worker.log" "evaluation thread" "${pids[-1]}" worker

# check_run NAME REASON [WATCH_OUT]: the files of a run stopped early; with WATCH_OUT, its cost is
# the last best watch received.
check_run() {
    "$cli" evaluate --scenario "$scenario" --x "$tmp/$1/result.json" >"$tmp/$1.evaluate.json" \
        || fail "evaluate of $1 failed"
    "$py" - "$tmp" "$1" "$2" "${3:-}" <<'PY' || fail "$1: $(tail -5 "$tmp/$1.log")"
import csv, json, sys
tmp, name, reason, watch = sys.argv[1:]
out = f"{tmp}/{name}"
r = json.load(open(f"{out}/result.json"))
assert r["stop_reason"] == reason, (r["stop_reason"], reason)
assert 0 < r["evaluations"] < 5000000, r["evaluations"]
cost = r["cost"]["total"]
assert json.load(open(f"{tmp}/{name}.evaluate.json"))["cost"]["total"] == cost
rows = list(csv.reader(open(f"{out}/trajectory.csv")))
assert len(rows) - 1 == r["trajectory"]["rows"] and len(rows) > 10, len(rows)
summary = json.loads(open(f"{tmp}/{name}.out").read().strip().splitlines()[-1])
assert summary["stop_reason"] == reason and summary["cost"] == cost, summary
log = open(f"{tmp}/{name}.log").read().splitlines()
assert log[0].startswith("request id: " + summary["request_id"] + " "), log[0]
if watch:
    lines = [json.loads(l) for l in open(watch) if l.strip()]
    bests = [l for l in lines if l["type"] == "best"]
    assert bests, "watch received no best trajectory"
    assert bests[-1]["cost"] == cost, (bests[-1]["cost"], cost)
    assert bests[-1]["evaluations"] == r["evaluations"], (bests[-1]["evaluations"], r["evaluations"])
    progress = [l for l in lines if l["type"] == "progress"]
    # Progress travels on its own topic: the last one watch took may precede the final best.
    assert progress and progress[-1]["best_cost"] >= cost, (progress[-1:], cost)
    assert lines[-1]["type"] == "status" and lines[-1]["state"] == "CANCELLED", lines[-1]
print(f"{name}: {reason}, {r['evaluations']} evaluations, cost {cost!r}")
PY
}

# SIGINT 2 s after the request runs; watch follows it.
id="interrupt-$$"
"$cli" watch --request "$id" >"$tmp/int.watch" 2>"$tmp/watch.log" &
watch_pid=$!; pids+=($watch_pid)
wait_for_process_log "$tmp/watch.log" "following a coordinator" "$watch_pid" watch
"$cli" plan "${long[@]}" --request-id "$id" --out "$tmp/int" >"$tmp/int.out" 2>"$tmp/int.log" &
pid=$!; pids+=($pid)
wait_for_process_log "$tmp/int.log" "request '$id' RUNNING" "$pid" plan
sleep 2
kill -INT "$pid"
wait_exit "$pid" "plan after SIGINT"
[ "$rc" -eq 4 ] || fail "SIGINT: exit $rc, expected 4: $(tail -5 "$tmp/int.log")"
grep -q "cancelling request '$id'" "$tmp/int.log" || fail "the plan did not cancel its request"
wait_exit "$watch_pid" "watch --request after the request ended"
check_run int interrupted "$tmp/int.watch"

# Cancelled by another client.
"$cli" plan "${long[@]}" --request-id "cancel-$$" --out "$tmp/cancel" >"$tmp/cancel.out" \
    2>"$tmp/cancel.log" &
pid=$!; pids+=($pid)
wait_for_process_log "$tmp/cancel.log" "RUNNING" "$pid" plan
# Without the request's token (another user's token directory), or with a wrong one, a cancel
# from another participant does not count (docs/protocol.md, "Who may cancel").
rc=0
TRAJSWARM_TOKEN_DIR="$tmp/no-tokens" "$cli" cancel "cancel-$$" >/dev/null 2>"$tmp/no_token.log" || rc=$?
[ "$rc" -eq 2 ] || fail "cancel without a token: exit $rc, expected 2"
grep -q "no cancel token for request 'cancel-$$'" "$tmp/no_token.log" ||
    fail "cancel without a token: $(cat "$tmp/no_token.log")"
rc=0
"$cli" cancel "cancel-$$" --token "$(printf '%064d' 0)" --wait 2 >/dev/null 2>"$tmp/bad_token.log" || rc=$?
[ "$rc" -eq 1 ] || fail "cancel with a wrong token: exit $rc, expected 1 (not cancelled)"
kill -0 "$pid" 2>/dev/null || fail "a cancel with a wrong token ended the plan"
"$cli" cancel "cancel-$$" >/dev/null 2>"$tmp/cancel_command.log" || fail "cancel: $(cat "$tmp/cancel_command.log")"
wait_exit "$pid" "plan after a cancel"
[ "$rc" -eq 4 ] || fail "cancel: exit $rc, expected 4: $(tail -5 "$tmp/cancel.log")"
check_run cancel cancelled

# --timeout and --max-wall-seconds.
rc=0
"$cli" plan "${long[@]}" --timeout 4 --out "$tmp/timeout" >"$tmp/timeout.out" 2>"$tmp/timeout.log" || rc=$?
[ "$rc" -eq 4 ] || fail "--timeout: exit $rc, expected 4: $(tail -5 "$tmp/timeout.log")"
check_run timeout timeout
rc=0
"$cli" plan "${long[@]}" --max-wall-seconds 1 --out "$tmp/wall" >"$tmp/wall.out" 2>"$tmp/wall.log" || rc=$?
[ "$rc" -eq 4 ] || fail "--max-wall-seconds: exit $rc, expected 4: $(tail -5 "$tmp/wall.log")"
check_run wall max_wall_seconds

# watch started in the background (SIGINT ignored on entry) stops on SIGINT.
"$cli" watch >/dev/null 2>"$tmp/watch_all.log" &
pid=$!; pids+=($pid)
wait_for_process_log "$tmp/watch_all.log" "following a coordinator" "$pid" watch
kill -INT "$pid"
wait_exit "$pid" "watch after SIGINT"
[ "$rc" -eq 0 ] || fail "watch after SIGINT: exit $rc, expected 0"
echo "plan interrupt CLI (distributed): all checks passed"
