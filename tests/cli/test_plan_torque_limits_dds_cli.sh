#!/usr/bin/env bash
# `enforce_torque_limits: true` over DDS (issue 19): the limits file's torque limits travel in
# PlanRequest and Problem, so a coordinator and a worker plan the torque-limited scenario of
# test_plan_torque_limits_cli.sh (free.yaml, a 15 kg gripper, joint 1 limited to 150 N m) to the
# in-process result, bit for bit: result.json (timings aside), trajectory.csv, history.csv and
# torques.csv are identical, the cost is the same double, the torques are enforced and within
# their limits (max_ratio <= 1) and the rows were slowed for them. With the same limits file
# but no torque_limits (and the URDF's efforts 0) the plan is refused, naming the key.
# DDS domain 209 (no other test uses it).
# Usage: test_plan_torque_limits_dds_cli.sh TRAJSWARM DEPLOY_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../support/processes.sh"
cli="$1"
deploy="$2"
readonly domain=209
readonly dds=(--domain "$domain" --profile "$deploy/dds/loopback.xml")
start_process_test trajswarm_torque_dds 25

# The scenario of test_plan_torque_limits_cli.sh's "slowed" case, in $tmp/NAME/.
write_case() {  # name, limits file lines
    mkdir -p "$tmp/$1"
    printf '%s\n' "acceleration_limits: [5.5, 5.5, 5.5, 14.0, 14.0, 27.0]" "${@:2}" \
        > "$tmp/$1/limits.yaml"
    sed -e "s#urdf: ../robots/kr15/kr15.urdf#urdf: $deploy/robots/kr15/kr15.urdf#" \
        -e "s#limits: ../robots/kr15/kr15_limits.yaml#limits: limits.yaml#" \
        -e "s#^start:#tool:\n  name: gripper\n  tcp: {position: [0, 0, 0.1]}\n  spheres: [{position: [0, 0, 0.05], radius: 0.04}]\n  payload: {mass: 15, centre_of_mass: [0, 0, 0.1]}\nstart:#" \
        "$deploy/scenarios/free.yaml" > "$tmp/$1/scenario.yaml"
    echo "enforce_torque_limits: true" >> "$tmp/$1/scenario.yaml"
}
write_case slowed "torque_limits: [150, 1630, 570, 110, 120, 10]"
request=(--scenario "$tmp/slowed/scenario.yaml" --algorithm pso --seed 1 --max-evaluations 1000)

"$cli" plan --in-process "${request[@]}" --threads 1 --out "$tmp/ref" > "$tmp/ref.out" \
    2> "$tmp/ref.log" || fail "in-process plan exited $?"

"$cli" coordinator "${dds[@]}" --state-dir "$tmp/state" > "$tmp/coordinator.log" 2>&1 &
pids+=($!)
"$cli" worker "${dds[@]}" --threads 1 --name torque-worker > "$tmp/worker.log" 2>&1 &
pids+=($!)
for _ in $(seq 300); do
    grep -q "worker 'torque-worker' joined" "$tmp/coordinator.log" && break
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null || fail "a process exited early"; done
    sleep 0.1
done
grep -q "worker 'torque-worker' joined" "$tmp/coordinator.log" ||
    fail "the coordinator did not see the worker within 30 s"

code=0
"$cli" plan "${request[@]}" "${dds[@]}" --request-id torque-dds --timeout 30 --out "$tmp/dds" \
    > "$tmp/dds.out" 2> "$tmp/dds.log" || code=$?
[ "$code" = 0 ] || fail "DDS plan exited $code: $(tail -3 "$tmp/dds.log")"
grep -q "request 'torque-dds' answered by torque-worker=" "$tmp/coordinator.log" ||
    fail "the worker did not evaluate the request"

"$py" - "$tmp/ref" "$tmp/dds" <<'PY' || fail "DDS result differs from the in-process one"
import json, sys
ref, dds = (json.load(open(f"{d}/result.json")) for d in sys.argv[1:])
q, t = dds["torques"], dds["trajectory"]
assert dds["feasible"] is True, dds["infeasible_reasons"]
assert q["enforced"] is True and q["within_limits"] is True and q["max_ratio"] <= 1.0, q
assert dds["verdict"]["torque_checked"] is True, dds["verdict"]
assert t["cost_torque_time_scale"] > 1.0 and t["time_scale"] > 1.02 * t["kinematic_time_scale"], t
assert dds["cost"]["total"] == ref["cost"]["total"], (dds["cost"]["total"], ref["cost"]["total"])
for r in (ref, dds):
    for key in ("wall_seconds", "evaluation_seconds", "threads"):
        r.pop(key, None)
diff = sorted(k for k in set(ref) | set(dds) if ref.get(k) != dds.get(k))
assert not diff, f"result.json differs in {diff}"
print(f"cost {dds['cost']['total']!r} both ways, feasible, torque time scale "
      f"{t['cost_torque_time_scale']:.4f}, peak torque ratio {q['max_ratio']:.4f}")
PY
for f in trajectory.csv history.csv torques.csv; do
    cmp -s "$tmp/ref/$f" "$tmp/dds/$f" || fail "$f differs between DDS and in-process"
done

# Truly missing limits: the same scenario whose limits file has no torque_limits (the URDF's
# efforts are 0) is refused before anything is sent, with the key named.
write_case missing
code=0
"$cli" plan --scenario "$tmp/missing/scenario.yaml" --algorithm pso --seed 1 \
    --max-evaluations 100 "${dds[@]}" --timeout 10 --out "$tmp/missing/out" \
    > "$tmp/missing.out" 2> "$tmp/missing.log" || code=$?
[ "$code" = 2 ] || fail "missing torque limits: exit $code, expected 2"
grep -q "enforce_torque_limits: the robot has no torque limit on every joint" "$tmp/missing.log" ||
    fail "missing torque limits: no message: $(cat "$tmp/missing.log")"
echo "torque limits over DDS: ok"
