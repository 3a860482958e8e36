#!/usr/bin/env bash
# `trajswarm plan --in-process`: the three files and their contracts, the one-line JSON summary,
# re-evaluation of result.json with `trajswarm evaluate --x`, thread-count independence, exit 2
# for bad input.
# Usage: test_plan_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"

# A small plan: one line of JSON on stdout, logs (no carriage returns: not a terminal) on stderr.
"$cli" plan --in-process --scenario "$deploy/scenarios/one_obstacle.yaml" --algorithm pso \
    --seed 4 --threads 2 --max-evaluations 2000 --out "$tmp/run" >"$tmp/stdout" 2>"$tmp/stderr" \
    || fail "plan exited $?: $(cat "$tmp/stderr")"
[ "$(wc -l <"$tmp/stdout")" -eq 1 ] || fail "stdout is not one line: $(cat "$tmp/stdout")"
if grep -q $'\r' "$tmp/stderr"; then fail "progress line written although stderr is no terminal"; fi
for f in trajectory.csv result.json history.csv; do
    [ -s "$tmp/run/$f" ] || fail "missing $f"
done

"$py" - "$tmp/run" "$tmp/stdout" <<'PY' || fail "file contracts"
import csv, json, math, sys
run, stdout = sys.argv[1], sys.argv[2]
summary = json.loads(open(stdout).read())
for key in ["scenario", "algorithm", "seed", "feasible", "cost", "certified_min_clearance_m",
            "evaluations", "wall_seconds", "out"]:
    assert key in summary, key
r = json.load(open(run + "/result.json"))
for key in ["scenario", "algorithm", "parameters", "seed", "threads", "stop_reason", "evaluations",
            "evaluations_to_first_feasible", "wall_seconds", "evaluation_seconds", "feasible",
            "cost", "execution_time_s", "min_clearance_m", "min_manipulability",
            "certified_min_clearance_m", "certified_samples", "all_dense_samples_reachable",
            "trajectory", "nurbs", "x"]:
    assert key in r, key
assert r["scenario"] == "one_obstacle" and r["algorithm"] == "pso" and r["seed"] == 4
assert r["threads"] == 2
assert summary["cost"] == r["cost"]["total"] and summary["evaluations"] == r["evaluations"]
assert 0 < r["evaluations"] <= 2000, r["evaluations"]
assert r["stop_reason"] == "max_evaluations"
assert set(r["parameters"]) >= {"swarm_size", "c1", "c2", "max_iterations"}
assert r["parameters"]["max_iterations"] == 2000 // 30
assert r["feasible"] is True and r["cost"]["feasible"] is True
assert r["certified_samples"] == 10 * 63 + 1
assert r["certified_min_clearance_m"] > 0 and r["all_dense_samples_reachable"] is True
assert r["certified_min_clearance_m"] <= r["min_clearance_m"] + 1e-12
assert 1 <= r["evaluations_to_first_feasible"] <= r["evaluations"]
n = r["nurbs"]
assert n["degree"] == 3 and len(n["weights"]) == len(n["control_points"])
assert len(n["knots"]) == len(n["control_points"]) + n["degree"] + 1
assert all(len(p) == 3 for p in n["control_points"])
assert len(r["x"]) == 33

t = r["trajectory"]
assert t["rate_hz"] == 250 and t["time_scale"] >= 1
rows = list(csv.reader(open(run + "/trajectory.csv")))
header = rows[0]
expected = (["t"] + ["q%d" % j for j in range(1, 7)] + ["qd%d" % j for j in range(1, 7)]
            + ["qdd%d" % j for j in range(1, 7)] + ["x", "y", "z", "qw", "qx", "qy", "qz"])
assert header == expected, header
data = [[float(v) for v in row] for row in rows[1:]]
assert len(data) == t["rows"] and all(len(row) == 26 for row in data)
for i, row in enumerate(data):
    assert abs(row[0] - i / 250) < 1e-12, (i, row[0])
    assert abs(sum(v * v for v in row[22:26]) - 1) < 1e-12
assert abs(data[-1][0] - t["exported_duration_s"]) < 1e-12

h = list(csv.reader(open(run + "/history.csv")))
assert h[0] == ["iteration", "evaluations", "best_cost", "mean_cost"], h[0]
assert len(h) - 1 == r["iterations"]
assert int(h[-1][1]) == r["evaluations"]
best = [float(row[2]) for row in h[1:]]
assert all(a >= b for a, b in zip(best, best[1:])), "best cost must not increase"
PY

# The reported cost is reproduced bit for bit by evaluating result.json's "x".
"$cli" evaluate --scenario "$deploy/scenarios/one_obstacle.yaml" --x "$tmp/run/result.json" \
    >"$tmp/evaluate.json" || fail "evaluate --x result.json"
"$py" - "$tmp/run/result.json" "$tmp/evaluate.json" <<'PY' || fail "re-evaluated cost differs"
import json, sys
r = json.load(open(sys.argv[1])); e = json.load(open(sys.argv[2]))
assert e["cost"]["total"] == r["cost"]["total"], (e["cost"]["total"], r["cost"]["total"])
assert e["cost"] == r["cost"]
PY

# One thread gives the same result as two.
"$cli" plan --in-process --scenario "$deploy/scenarios/one_obstacle.yaml" --algorithm pso \
    --seed 4 --threads 1 --max-evaluations 2000 --out "$tmp/run1" >/dev/null 2>&1 \
    || fail "plan with one thread"
"$py" - "$tmp/run/result.json" "$tmp/run1/result.json" <<'PY' || fail "1 vs 2 threads differ"
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert a["cost"] == b["cost"] and a["x"] == b["x"] and a["nurbs"] == b["nurbs"]
PY
cmp -s "$tmp/run/trajectory.csv" "$tmp/run1/trajectory.csv" || fail "trajectory.csv differs"
cmp -s "$tmp/run/history.csv" "$tmp/run1/history.csv" || fail "history.csv differs"

# Bad input: a message on stderr, exit 2, nothing on stdout.
expect_usage_error() {
    set +e
    out=$(timeout 20 "$cli" "$@" 2>"$tmp/err"); rc=$?  # 124 if it ran on instead
    set -e
    [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2"
    [ -s "$tmp/err" ] || fail "'$*' printed no message"
    [ -z "$out" ] || fail "'$*' printed on stdout: $out"
}
free="$deploy/scenarios/free.yaml"
base=(plan --in-process --scenario "$free" --max-evaluations 100 --out "$tmp/bad")
expect_usage_error "${base[@]}" --algorithm tabu --seed 1
expect_usage_error "${base[@]}" --algorithm ga --seed -1
expect_usage_error "${base[@]}" --algorithm ga --seed abc
expect_usage_error "${base[@]}" --algorithm ga --seed 1.5
expect_usage_error "${base[@]}" --algorithm ga --seed 1 --threads 0
expect_usage_error "${base[@]}" --algorithm ga --seed 1 --threads -2
expect_usage_error "${base[@]}" --algorithm ga --seed 1 --threads two
expect_usage_error plan --in-process --scenario "$free" --algorithm ga --seed 1 --max-evaluations 0
expect_usage_error plan --in-process --scenario "$free" --algorithm ga --seed 1 --max-evaluations -5
expect_usage_error plan --in-process --scenario "$free" --algorithm ga --seed 1 --max-evaluations x
expect_usage_error plan --in-process --scenario "$free" --algorithm ga --seed 1 --max-evaluations 10 \
    --out "$tmp/bad"
expect_usage_error "${base[@]}" --algorithm ga --seed 1 --param nonsense=1
expect_usage_error "${base[@]}" --algorithm ga --seed 1 --param population=nan
expect_usage_error plan --in-process --scenario "$tmp/missing.yaml" --algorithm ga --seed 1 \
    --out "$tmp/bad"
touch "$tmp/a_file"
expect_usage_error plan --in-process --scenario "$free" --algorithm ga --seed 1 \
    --out "$tmp/a_file/sub"
expect_usage_error plan --in-process --algorithm ga --seed 1
# Without --in-process the request goes to a coordinator over DDS (tests/coordinator covers it);
# with none on the domain (212: no other test uses it) it gives up after --timeout (exit 5:
# nothing evaluated, nothing written) and says why.
set +e
out=$("$cli" plan --scenario "$free" --algorithm ga --seed 1 --out "$tmp/dds" --domain 212 \
    --timeout 1 2>"$tmp/err"); rc=$?
set -e
[ "$rc" -eq 5 ] || fail "DDS plan without a coordinator exited $rc, expected 5"
grep -qi "coordinator" "$tmp/err" || fail "no message about the coordinator: $(cat "$tmp/err")"
[ -z "$out" ] || fail "DDS plan without a coordinator printed on stdout: $out"
# Options of the other mode are refused.
expect_usage_error plan --scenario "$free" --algorithm ga --seed 1 --out "$tmp/dds" --threads 2
# The worker checks its options before it joins any DDS domain (212: unused by other tests, in
# case a check regressed and it started serving).
expect_usage_error worker --domain 212 --threads -1
expect_usage_error worker --domain 212 --idle-spin-us -1
expect_usage_error worker --domain 212 --idle-spin-us 1000001
expect_usage_error worker --domain 212 --idle-spin-us soon
expect_usage_error worker --domain 212 --cpus 0-
expect_usage_error worker --domain 212 --cpus ""
# One past the highest CPU number the kernel could ever bring online.
absent_cpu=$("$py" -c 'import re; print(int(re.split("[,-]", open("/sys/devices/system/cpu/possible").read().strip())[-1]) + 1)')
expect_usage_error worker --domain 212 --cpus "$absent_cpu"
grep -Eq "is not available|beyond the largest" "$tmp/err" \
    || fail "no reason for an absent CPU: $(cat "$tmp/err")"
expect_usage_error coordinator --domain 212 --state-dir "$tmp/state" --cpus x
# Runs "$@" in the background, logging to $tmp/service.log, and waits up to 30 s for PATTERN
# in that log; sets service_pid (in pids, so the EXIT trap stops it); stop_service stops it and
# checks exit 0.
start_service() {
    local pattern="$1"
    shift
    "$cli" "$@" 2>"$tmp/service.log" &
    service_pid=$!
    pids+=("$service_pid")
    for _ in $(seq 300); do
        grep -q "$pattern" "$tmp/service.log" && return 0
        kill -0 "$service_pid" 2>/dev/null || fail "'$*' exited: $(cat "$tmp/service.log")"
        sleep 0.1
    done
    fail "'$*' did not log '$pattern' within 30 s: $(cat "$tmp/service.log")"
}
stop_service() {
    kill -TERM "$service_pid"
    wait "$service_pid" || fail "'$1' exited $? on SIGTERM"
    forget_pid "$service_pid"
}
# --cpus pins every thread of the worker, Fast DDS's included; --threads 0 then means one thread
# per CPU given.
last_cpu=$("$py" -c 'import os; print(max(os.sched_getaffinity(0)))')
start_service "evaluation thread" worker --domain 212 --cpus "$last_cpu" --threads 0 \
    --name cpus-check
grep -qF "': 1 evaluation thread(s)" "$tmp/service.log" \
    || fail "worker --cpus: $(cat "$tmp/service.log")"
checked=0
for status in /proc/"$service_pid"/task/*/status; do
    allowed=$(awk '/^Cpus_allowed_list/ {print $2}' "$status" 2>/dev/null) || continue
    [ "$allowed" = "$last_cpu" ] || fail "worker thread $status on CPUs $allowed, not $last_cpu"
    checked=$((checked + 1))
done
[ "$checked" -ge 3 ] || fail "worker has too few threads to check ($checked)"
stop_service "pinned worker"
# An idle coordinator sleeps until a sample arrives or its 50 ms tick is due: about 40 wake-ups
# of its main thread in 2 s (polling every 2 ms, as while a request runs, would be 1,000).
start_service "coordinator serving" coordinator --domain 212 --state-dir "$tmp/state"
main_status=/proc/$service_pid/task/$service_pid/status
before=$(awk '/^voluntary_ctxt_switches/ {print $2}' "$main_status") || fail "coordinator gone"
sleep 2
after=$(awk '/^voluntary_ctxt_switches/ {print $2}' "$main_status") || fail "coordinator gone"
[ $((after - before)) -lt 200 ] || fail "idle coordinator woke $((after - before)) times in 2 s"
stop_service "idle coordinator"
[ ! -e "$tmp/bad/result.json" ] || fail "a failed run wrote result.json"
echo "plan CLI: all checks passed"
