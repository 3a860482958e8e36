#!/usr/bin/env bash
# The plot tools' joint limits (deploy/tools/trajswarm_plot/limits.py): the joint_limits block
# `trajswarm plan` writes equals the robot files' limits read independently; a result.json
# carrying a joint_limits block is drawn against those limits, with or without its scenario; one without it
# falls back to the scenario's robot files (URDF and limits YAML), exactly what read_joint_limits
# gives; a malformed block is an input error (exit 2 of the tool), null is an unbounded limit.
# About 10 s, no DDS.
# Usage: test_plot_limits_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
scenario="$deploy/scenarios/free.yaml"
"$cli" plan --in-process --scenario "$scenario" --algorithm pso --seed 1 --max-evaluations 300 \
    --threads 1 --out "$tmp/plain" >/dev/null 2>"$tmp/plan.log" || fail "plan: $(cat "$tmp/plan.log")"
cp -r "$tmp/plain" "$tmp/recorded"

"$py" - "$deploy" "$tmp" "$scenario" <<'PY' || fail "joint limits of the plot tools"
import json, math, os, sys
deploy, tmp, scenario_file = sys.argv[1:]
sys.path.insert(0, os.path.join(deploy, "tools"))
import trajswarm_plot as lib
import plot_result

scenario = lib.ScenarioInfo(scenario_file)
from_files = lib.read_joint_limits(scenario.urdf, scenario.limits_file)
written = lib.read_result(os.path.join(tmp, "plain"))
# What trajswarm writes: the limits of the robot files, read here independently (URDF + YAML).
recorded_by_plan = lib.limits_from_result(written)
assert recorded_by_plan is not None, "result.json does not record its joint limits"
assert recorded_by_plan.names == from_files.names, (recorded_by_plan.names, from_files.names)
for field in ("lower", "upper", "velocity", "acceleration"):
    assert list(getattr(recorded_by_plan, field)) == list(getattr(from_files, field)), field
assert recorded_by_plan.acceleration_source == os.path.basename(scenario.limits_file), \
    recorded_by_plan.acceleration_source
# Without the block (a result.json of before): the robot files' limits, value for value.
plain = {k: v for k, v in written.items() if k != lib.RESULT_LIMITS_KEY}
fallback = lib.joint_limits_of(plain, scenario)
for field in ("lower", "upper", "velocity", "acceleration"):
    assert list(getattr(fallback, field)) == list(getattr(from_files, field)), field
assert lib.joint_limits_of(plain, None) is None

# With the block (values unlike the robot files', an unbounded joint 6): those limits.
block = {"names": [f"j{k}" for k in range(1, 7)],
         "lower_rad": [-1.0, -1.1, -1.2, -1.3, -1.4, None],
         "upper_rad": [1.0, 1.1, 1.2, 1.3, 1.4, None],
         "velocity_rad_s": [0.5, 0.6, 0.7, 0.8, 0.9, 1.0],
         "acceleration_rad_s2": [2.0, 2.1, 2.2, 2.3, 2.4, 2.5],
         "acceleration_source": "test"}
path = os.path.join(tmp, "recorded", "result.json")
recorded = dict(plain, joint_limits=block)
json.dump(recorded, open(path, "w"))
limits = lib.joint_limits_of(lib.read_result(os.path.join(tmp, "recorded")), scenario)
assert limits.names == block["names"] and limits.acceleration_source == "test"
assert list(limits.velocity) == block["velocity_rad_s"]
assert list(limits.acceleration) == block["acceleration_rad_s2"]
assert list(limits.lower[:5]) == block["lower_rad"][:5] and limits.lower[5] == -math.inf
assert limits.upper[5] == math.inf

# plot_result draws the joints against them, even with no scenario file at all.
drawn = []
draw = plot_result.plot_joint_quantity
def spy(trajectory, limits, *rest):
    drawn.append(limits)
    return draw(trajectory, limits, *rest)
plot_result.plot_joint_quantity = spy
json.dump(dict(recorded, scenario_file="/nonexistent/free.yaml"), open(path, "w"))
plot_result.plot_result(os.path.join(tmp, "recorded"), out_dir=os.path.join(tmp, "pngs"))
assert len(drawn) == 3 and all(d is not None for d in drawn), drawn
assert list(drawn[2].acceleration) == block["acceleration_rad_s2"]
assert list(drawn[1].velocity) == block["velocity_rad_s"]

# A malformed block is an input error.
for broken in ({**block, "velocity_rad_s": [1.0] * 5}, {**block, "names": None},
               {k: v for k, v in block.items() if k != "upper_rad"}):
    try:
        lib.limits_from_result({"joint_limits": broken})
    except lib.PlotInputError as error:
        assert "joint_limits" in str(error), error
    else:
        raise AssertionError(f"accepted {broken}")
print("plot limits: result.json's block used (with and without a scenario), robot files otherwise")
PY

# The tool itself: exit 2 with the message for a malformed block.
"$py" - "$tmp/recorded/result.json" <<'PY'
import json, sys
result = json.load(open(sys.argv[1]))
result["joint_limits"]["acceleration_rad_s2"] = "fast"
json.dump(result, open(sys.argv[1], "w"))
PY
rc=0
"$cli" plot --result "$tmp/recorded" --out "$tmp/bad" >/dev/null 2>"$tmp/err" || rc=$?
[ "$rc" -eq 2 ] || fail "plot with a malformed joint_limits: exit $rc, expected 2: $(cat "$tmp/err")"
grep -q "joint_limits" "$tmp/err" || fail "plot with a malformed joint_limits: $(cat "$tmp/err")"
echo "plot limits CLI: all checks passed"
