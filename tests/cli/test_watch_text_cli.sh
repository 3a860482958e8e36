#!/usr/bin/env bash
# `trajswarm watch --format text` follows a distributed plan: one progress line per update (not a
# terminal: at most one a second per request, plus state changes), ending with the request's
# final state and best cost, equal to the plan's result.json. Every process takes its domain from
# TRAJSWARM_DOMAIN=216 (no other test uses it), so the variable is also tested end to end.
# Usage: test_watch_text_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
export TRAJSWARM_DOMAIN=216


"$cli" coordinator --state-dir "$tmp/state" 2>"$tmp/coordinator.log" &
pids+=($!); wait_for_process_log "$tmp/coordinator.log" "coordinator serving" "${pids[-1]}" coordinator
grep -q "domain 216" "$tmp/coordinator.log" || fail "coordinator not on TRAJSWARM_DOMAIN: $(cat "$tmp/coordinator.log")"
"$cli" worker --threads 1 --name watch-text 2>"$tmp/worker.log" &
pids+=($!); wait_for_process_log "$tmp/worker.log" "evaluation thread" "${pids[-1]}" worker

id="watch-text-$$"
"$cli" watch --format text --request "$id" >"$tmp/watch.out" 2>"$tmp/watch.log" &
watch_pid=$!
pids+=($watch_pid)
wait_for_process_log "$tmp/watch.log" "following a coordinator (domain 216)" "$watch_pid" watch

"$cli" plan --scenario "$deploy/scenarios/two_obstacles.yaml" --algorithm pso --seed 2 \
    --max-evaluations 16000 --request-id "$id" --out "$tmp/run" >/dev/null 2>"$tmp/plan.log" \
    || fail "plan: $(cat "$tmp/plan.log")"
for _ in $(seq 100); do kill -0 "$watch_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$watch_pid" 2>/dev/null && fail "watch --request did not exit after the request ended"
wait "$watch_pid" || fail "watch exited $? for a SUCCEEDED request: $(cat "$tmp/watch.log")"

"$py" - "$tmp/watch.out" "$tmp/run/result.json" "$id" <<'PY' || fail "watch text: $(cat "$tmp/watch.out")"
import json, re, sys
lines = open(sys.argv[1]).read().splitlines()
result = json.load(open(sys.argv[2])); rid = sys.argv[3]
pattern = re.compile(rf"^{re.escape(rid)}  (\S+) +iteration (\d+)  evaluations (\d+)  best (\S+)  "
                     r"(\d+) eval/s  feasible (yes|no|\?)(  \((.*)\))?$")
parsed = []
for line in lines:
    assert "\x1b" not in line and "{" not in line, f"not a text line: {line!r}"
    m = pattern.match(line)
    assert m, f"unexpected line {line!r}"
    parsed.append(m)
assert len(parsed) >= 2, lines
running = [m for m in parsed if m.group(1) == "RUNNING" and int(m.group(3)) > 0]
assert running, "no progress line while running"
assert any(int(m.group(5)) > 0 for m in running), "no evaluations/s while running"
iterations = [int(m.group(2)) for m in parsed]
assert iterations == sorted(iterations), iterations
last = parsed[-1]
assert last.group(1) == "SUCCEEDED", last.group(0)
assert int(last.group(3)) == result["evaluations"], (last.group(3), result["evaluations"])
assert float(last.group(4)) == float(f"{result['cost']['total']:.6g}"), (last.group(4), result["cost"])
assert last.group(8) == result["stop_reason"], (last.group(8), result["stop_reason"])
# Not a terminal: the first progress line, then at most about one a second.
assert len(running) <= 2 + 2 * max(1.0, result["wall_seconds"]), (len(running), result["wall_seconds"])
print(f"{len(lines)} lines, {len(running)} while running")
PY
echo "watch text CLI: all checks passed"
