#!/usr/bin/env bash
# `enforce_torque_limits: true` end to end: free.yaml with a 15 kg gripper and tight torque
# limits on joint 1 (which gravity does not load) plans to a feasible result whose rows were slowed
# for the torques (result.json: time_scale above kinematic_time_scale, torques within the limits,
# verdict.torque_checked); with joint 2 unable to hold the arm, plan exits 3 and result.json's
# infeasible_reasons names gravity, the joint and the time.
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"

write_case() {  # name, torque_limits
    mkdir -p "$tmp/$1"
    cat > "$tmp/$1/limits.yaml" <<YAML
acceleration_limits: [5.5, 5.5, 5.5, 14.0, 14.0, 27.0]
torque_limits: $2
YAML
    sed -e "s#urdf: ../robots/kr15/kr15.urdf#urdf: $deploy/robots/kr15/kr15.urdf#" \
        -e "s#limits: ../robots/kr15/kr15_limits.yaml#limits: limits.yaml#" \
        -e "s#^start:#tool:\n  name: gripper\n  tcp: {position: [0, 0, 0.1]}\n  spheres: [{position: [0, 0, 0.05], radius: 0.04}]\n  payload: {mass: 15, centre_of_mass: [0, 0, 0.1]}\nstart:#" \
        "$deploy/scenarios/free.yaml" > "$tmp/$1/scenario.yaml"
    echo "enforce_torque_limits: true" >> "$tmp/$1/scenario.yaml"
}
plan() {  # name -> exit status
    local status=0
    "$cli" plan --in-process --scenario "$tmp/$1/scenario.yaml" --algorithm pso --seed 1 \
        --max-evaluations 2000 --threads 1 --out "$tmp/$1/out" > "$tmp/$1/plan.log" 2>&1 ||
        status=$?
    echo "$status"
}

write_case slowed "[150, 1630, 570, 110, 120, 10]"
status=$(plan slowed)
[ "$status" -eq 0 ] || { cat "$tmp/slowed/plan.log" >&2; fail "slowed plan exited $status"; }
"$py" - "$tmp/slowed/out" <<'PY' || fail "slowed: result.json"
import json, sys
j = json.load(open(f"{sys.argv[1]}/result.json"))
t, q, v = j["trajectory"], j["torques"], j["verdict"]
assert j["feasible"] is True, j["infeasible_reasons"]
assert q["enforced"] is True and q["within_limits"] is True and q["max_ratio"] <= 1.0, q
assert v["torque_checked"] is True and v["rows_over_torque_limits"] == 0, v
assert t["time_scale"] > 1.02 * t["kinematic_time_scale"], t
assert t["cost_torque_time_scale"] > 1.0, t
print(f"slowed: time scale {t['time_scale']:.3f} (kinematic {t['kinematic_time_scale']:.3f}), "
      f"peak torque ratio {q['max_ratio']:.4f}, time ratio {t['time_ratio']:.4f}")
PY

write_case static "[970, 300, 570, 110, 120, 10]"
status=$(plan static)
[ "$status" -eq 3 ] || { cat "$tmp/static/plan.log" >&2; fail "static plan exited $status, not 3"; }
"$py" - "$tmp/static/out" <<'PY' || fail "static: result.json"
import json, sys
j = json.load(open(f"{sys.argv[1]}/result.json"))
assert j["feasible"] is False
reasons = [r for r in j["infeasible_reasons"] if "gravity alone exceeds a torque limit" in r]
assert reasons and "joint joint_2 holds" in reasons[0] and "(t = " in reasons[0], j["infeasible_reasons"]
assert j["verdict"]["static_torque_rows"] > 0
print("static:", reasons[0])
PY

# A bad value is refused with the field and its line.
write_case bad "[970, 1630, 570, 110, 120, 10]"
sed -i 's/^enforce_torque_limits: true/enforce_torque_limits: yes please/' "$tmp/bad/scenario.yaml"
status=0
"$cli" plan --in-process --scenario "$tmp/bad/scenario.yaml" --algorithm pso --seed 1 --max-evaluations 10 --threads 1 --out "$tmp/bad/out" \
    > "$tmp/bad/plan.log" 2>&1 || status=$?
[ "$status" -ne 0 ] || fail "a bad enforce_torque_limits was accepted"
grep -q "enforce_torque_limits: expected true or false, got 'yes please' (line [0-9]*)" \
    "$tmp/bad/plan.log" || { cat "$tmp/bad/plan.log" >&2; fail "bad value message"; }
echo "torque limits CLI: ok"
