#!/usr/bin/env bash
# Never lose work, in process (issue 17): `plan --in-process` started in the background by this
# script (so SIGINT arrives ignored, as for any background job of a non-interactive shell) and
# sent SIGINT after 2 s writes the best so far: exit 4, result.json "stop_reason": "interrupted",
# trajectory.csv with its rows, and a cost equal, bit for bit, to the last best the progress output
# reported (and to an independent re-evaluation of result.json's x). SIGTERM, --timeout and
# --max-wall-seconds do the same with their own stop reasons. No DDS.
# Usage: test_plan_interrupt_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
scenario="$deploy/scenarios/two_obstacles.yaml"
# A budget that takes minutes: only a stop from outside ends these runs within the test.
long=(--scenario "$scenario" --algorithm pso --seed 4 --threads 1 --max-evaluations 5000000)

# The case under test: a background job of this shell has SIGINT ignored.
sleep 5 & probe=$!
ignored=$(sed -n 's/^SigIgn:\s*//p' "/proc/$probe/status")
kill "$probe"; wait "$probe" 2>/dev/null || true
(( (16#$ignored & 2) != 0 )) || fail "background jobs do not start with SIGINT ignored here (SigIgn $ignored): the test would prove nothing"

# check_run DIR LOG STDOUT REASON: the files of a run stopped early, against its log.
check_run() {
    "$cli" evaluate --scenario "$scenario" --x "$1/result.json" >"$1/evaluate.json" \
        || fail "evaluate of $1/result.json failed"
    "$py" - "$1" "$2" "$3" "$4" <<'PY' || fail "$1: $(tail -5 "$2")"
import csv, json, re, sys
out, log, stdout, reason = sys.argv[1:]
r = json.load(open(f"{out}/result.json"))
assert r["stop_reason"] == reason, (r["stop_reason"], reason)
assert r["evaluations"] < 5000000, r["evaluations"]
cost = r["cost"]["total"]
# The last best the progress output reported, printed in full at the end.
reported = re.findall(r"plan: last iteration (\d+): best (\S+) after (\d+) evaluations", open(log).read())
assert reported, "no last-iteration line in the log"
iteration, best, evaluations = reported[-1]
assert float(best) == cost, (best, cost)
assert int(iteration) == r["iterations"] and int(evaluations) == r["evaluations"], (reported[-1], r["iterations"], r["evaluations"])
# Independent re-evaluation of the written decision vector, and the history's last best.
assert json.load(open(f"{out}/evaluate.json"))["cost"]["total"] == cost
history = list(csv.DictReader(open(f"{out}/history.csv")))
assert len(history) == r["iterations"] and float(history[-1]["best_cost"]) == cost
rows = list(csv.reader(open(f"{out}/trajectory.csv")))
assert len(rows) - 1 == r["trajectory"]["rows"] and len(rows) > 10, len(rows)
summary = json.loads(open(stdout).read().strip().splitlines()[-1])
assert summary["stop_reason"] == reason and summary["cost"] == cost, summary
print(f"{reason}: iteration {iteration}, {evaluations} evaluations, cost {cost!r}")
PY
}

# signalled_run NAME SIGNAL SECONDS: the long plan in the background, sent SIGNAL after SECONDS:
# exit 4 and the files of an interrupted run, in $tmp/NAME.
signalled_run() {
    "$cli" plan --in-process "${long[@]}" --out "$tmp/$1" >"$tmp/$1.out" 2>"$tmp/$1.log" &
    pid=$!; pids+=($pid)
    sleep "$3"
    kill "-$2" "$pid"
    wait_exit "$pid" "plan --in-process after SIG$2"
    [ "$rc" -eq 4 ] || fail "SIG$2: exit $rc, expected 4: $(tail -5 "$tmp/$1.log")"
    check_run "$tmp/$1" "$tmp/$1.log" "$tmp/$1.out" interrupted
}
signalled_run int INT 2
signalled_run term TERM 1

# --timeout and --max-wall-seconds end the run themselves.
rc=0
"$cli" plan --in-process "${long[@]}" --out "$tmp/timeout" --timeout 1 >"$tmp/timeout.out" \
    2>"$tmp/timeout.log" || rc=$?
[ "$rc" -eq 4 ] || fail "--timeout 1: exit $rc, expected 4: $(tail -5 "$tmp/timeout.log")"
check_run "$tmp/timeout" "$tmp/timeout.log" "$tmp/timeout.out" timeout
rc=0
"$cli" plan --in-process "${long[@]}" --out "$tmp/wall" --max-wall-seconds 1 >"$tmp/wall.out" \
    2>"$tmp/wall.log" || rc=$?
[ "$rc" -eq 4 ] || fail "--max-wall-seconds 1: exit $rc, expected 4: $(tail -5 "$tmp/wall.log")"
check_run "$tmp/wall" "$tmp/wall.log" "$tmp/wall.out" max_wall_seconds
"$py" -c "import json,sys; b=json.load(open(sys.argv[1]))['budget']; assert b['max_wall_seconds']==1, b" \
    "$tmp/wall/result.json" || fail "result.json budget lacks max_wall_seconds 1"

# Bad values are usage errors.
for bad in "--max-wall-seconds -1" "--max-wall-seconds nan" "--timeout -2"; do
    rc=0
    "$cli" plan --in-process "${long[@]}" --out "$tmp/bad" $bad >/dev/null 2>&1 || rc=$?
    [ "$rc" -eq 2 ] || fail "$bad: exit $rc, expected 2"
done
echo "plan interrupt CLI (in process): all checks passed"
