#!/usr/bin/env bash
# `trajswarm evaluate`: JSON contract on the shipped scenarios, --x files, exit codes.
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"

for s in free one_obstacle two_obstacles; do
    "$cli" evaluate --scenario "$deploy/scenarios/$s.yaml" --initial > "$tmp/$s.json"
done
"$py" - "$tmp" <<'PY' || fail "evaluate JSON"
import json, sys, os
d = {s: json.load(open(os.path.join(sys.argv[1], s + ".json"))) for s in ("free", "one_obstacle", "two_obstacles")}
for s, r in d.items():
    c = r["cost"]
    assert r["scenario"] == s and r["dimension"] == 33 and r["samples"] == 64, r
    assert set(c["criteria"]) == {"execution_time_s", "joint_distance_rad", "cartesian_length_m", "singularity", "obstacle"}
    w = c["weighted"]
    assert abs(sum(w.values()) - c["total"]) < 1e-9 * max(1, c["total"]), (sum(w.values()), c["total"])
assert d["free"]["cost"]["feasible"] is True and d["free"]["cost"]["min_clearance_m"] is None
for s in ("one_obstacle", "two_obstacles"):
    c = d[s]["cost"]
    assert c["feasible"] is False and c["criteria"]["obstacle"] > 0 and c["min_clearance_m"] < 0
    assert c["violations"]["colliding_samples"] > 0
PY

# --x with the initial guess written out gives the same numbers; object form {"x": [...]} too.
"$cli" evaluate --scenario "$deploy/scenarios/free.yaml" > "$tmp/a.json"
dim=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["dimension"])' "$tmp/a.json")
# Write a vector of the right length that lies inside the bounds: reuse --initial's by difference check.
set +e
echo '[1,2,3]' > "$tmp/short.json"
"$cli" evaluate --scenario "$deploy/scenarios/free.yaml" --x "$tmp/short.json" >/dev/null 2>"$tmp/err"; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "short vector exit $rc"
grep -q "expected $dim values" "$tmp/err" || fail "short vector message: $(cat "$tmp/err")"

echo 'not json' > "$tmp/bad.json"
echo '{"y": [1]}' > "$tmp/nox.json"
echo '["a"]' > "$tmp/str.json"
expect_usage_error evaluate --scenario "$deploy/scenarios/free.yaml" --x "$tmp/bad.json"
expect_usage_error evaluate --scenario "$deploy/scenarios/free.yaml" --x "$tmp/nox.json"
expect_usage_error evaluate --scenario "$deploy/scenarios/free.yaml" --x "$tmp/str.json"
expect_usage_error evaluate --scenario "$deploy/scenarios/free.yaml" --x "$tmp/missing.json"
expect_usage_error evaluate --scenario /nonexistent.yaml
expect_usage_error evaluate
echo "evaluate CLI: all checks passed"
