#!/usr/bin/env bash
# `trajswarm track`: computed-torque tracking of planned results. For each shipped scenario (a
# small PSO plan, seed 1): tracking.csv/json written with the documented fields; the GA-tuned
# gains beat the hand-set baseline on the criterion with model mismatch and sensor noise on; a
# perfect model without noise tracks to 1e-6 rad. Then `plot --tracking`, and bad input refused
# with exit 2.
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"

for scenario in free one_obstacle two_obstacles; do
    dir="$tmp/$scenario"
    # Exit 3 (written, not feasible) is a result too: tracking needs only its trajectory.
    status=0
    "$cli" plan --in-process --scenario "$deploy/scenarios/$scenario.yaml" --algorithm pso \
        --seed 1 --max-evaluations 3000 --threads 1 --out "$dir" > /dev/null 2>&1 || status=$?
    [ "$status" -eq 0 ] || [ "$status" -eq 3 ] || fail "plan $scenario exited $status"
    "$cli" track --result "$dir" --tune ga --population 8 --generations 4 --threads 2 \
        2> "$tmp/track.log" || { cat "$tmp/track.log" >&2; fail "track --tune ga on $scenario"; }
    [ -f "$dir/tracking.csv" ] && [ -f "$dir/tracking.json" ] || fail "$scenario: files missing"
    "$py" - "$dir" <<'PY' || fail "$scenario: tracking.json/csv content"
import csv, json, math, sys
d = sys.argv[1]
j = json.load(open(f"{d}/tracking.json"))
for run in (j, j["baseline"]):
    for key in ("rms_error_rad", "max_error_rad", "max_torque_ratio"):
        assert isinstance(run[key], float) and math.isfinite(run[key]) and run[key] > 0, key
    assert len(run["gains"]["kp"]) == 6 and len(run["gains"]["kv"]) == 6
    assert run["max_error_rad"] >= run["rms_error_rad"]
assert j["tuned"] is True and j["criterion"] == "itae"
assert j["baseline"]["gains"]["kp"] == [100.0] * 6, j["baseline"]["gains"]
# The tuned gains beat the baseline on the criterion (mismatch and noise are on by default).
assert j["simulation"]["payload_error_percent"] > 0 and j["simulation"]["noise_q_rad"] > 0
assert j["criterion_value"] < j["baseline"]["criterion_value"], (j["criterion_value"],
                                                                j["baseline"]["criterion_value"])
assert j["tuning_cost"] <= j["tuning"]["baseline_cost"]
p = j["planned_torques"]
assert len(p["peak_ratio"]) == 6 and 0 < p["max_ratio"] == max(p["peak_ratio"]), p
rows = list(csv.reader(open(f"{d}/tracking.csv")))
header = rows[0]
assert header[:2] == ["t", "q1"] and "q_d6" in header and "e3" in header and header[-1] == "tau6"
assert len(header) == 25 and len(rows) - 1 == j["simulation"]["steps"]
dt = float(rows[2][0]) - float(rows[1][0])
assert 0 < dt <= 1e-3 + 1e-12, dt
print(f"{d}: baseline itae {j['baseline']['criterion_value']:.4g}, tuned {j['criterion_value']:.4g}")
PY
done

# A perfect model without noise tracks the planned trajectory to 1e-6 rad.
"$cli" track --result "$tmp/two_obstacles" --payload-error 0 --inertia-error 0 --noise-q 0 \
    --noise-qd 0 --out "$tmp/perfect" 2> /dev/null || fail "perfect-model track"
"$py" -c "
import json, sys
j = json.load(open('$tmp/perfect/tracking.json'))
assert j['tuned'] is False and j['max_error_rad'] < 1e-6, j['max_error_rad']
" || fail "perfect model error above 1e-6 rad"

# The plots.
"$cli" plot --tracking "$tmp/two_obstacles" > "$tmp/plot.out" 2>&1 || { cat "$tmp/plot.out"; fail "plot --tracking"; }
for png in tracking_errors.png tracking_torques.png; do
    [ -s "$tmp/two_obstacles/$png" ] || fail "$png missing"
done

# Bad input: exit 2 with a message naming the problem.
expect_usage_error() {  # PATTERN ARGS...
    local pattern="$1"
    shift
    set +e
    "$cli" "$@" > /dev/null 2> "$tmp/err"
    local status=$?
    set -e
    [ "$status" -eq 2 ] || fail "'$*' exited $status, expected 2"
    grep -qi -- "$pattern" "$tmp/err" || { cat "$tmp/err" >&2; fail "'$*': no '$pattern' in message"; }
}
r="$tmp/free"
expect_usage_error "not finite" track --result "$r" --kp nan,100,100,100,100,100
expect_usage_error "expected 6" track --result "$r" --kv 1,2,3
expect_usage_error "positive" track --result "$r" --kp 100,100,-100,100,100,100
expect_usage_error "1 kHz" track --result "$r" --rate 500
expect_usage_error "mass" track --result "$r" --payload-mass -1
expect_usage_error "finite" track --result "$r" --noise-q nan
expect_usage_error "itae" track --result "$r" --criterion iae
expect_usage_error "tune" track --result "$r" --tune pso
expect_usage_error "population" track --result "$r" --tune ga --population 1
expect_usage_error "not a directory" track --result "$tmp/none"
expect_usage_error "trajectory.csv" track --result "$tmp"
expect_usage_error "tracking.json" plot --tracking "$tmp"
echo "ok"
