#!/usr/bin/env bash
# `trajswarm export`: a planned result exported as KRL and as a ROS JointTrajectory parses back
# (with parsers written here, independent of the exporter) to the joint values of trajectory.csv
# within 1e-6 rad; the KRL timing adds up to the trajectory's; csv is a byte copy; an infeasible
# result is refused without --force; bad input exits 2.
# Usage: test_export_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"

"$cli" plan --in-process --scenario "$deploy/scenarios/two_obstacles.yaml" --algorithm pso \
    --seed 3 --max-evaluations 1500 --threads 1 --out "$tmp/result" >/dev/null 2>"$tmp/err" \
    || fail "plan: $(cat "$tmp/err")"
feasible=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["feasible"])' "$tmp/result/result.json")
force=()
[ "$feasible" = True ] || force=(--force)   # the parse-back checks hold either way

"$cli" export --result "$tmp/result" --format krl --out "$tmp/krl" "${force[@]}" > "$tmp/krl.out"
"$cli" export --result "$tmp/result" --format ros --out "$tmp/ros" "${force[@]}" > "$tmp/ros.out"
"$cli" export --result "$tmp/result" --format csv --out "$tmp/csv" "${force[@]}" > "$tmp/csv.out"
[ "$(cat "$tmp/krl.out")" = "$tmp/krl/ts_two_obstacles.src
$tmp/krl/ts_two_obstacles.dat" ] || fail "krl printed $(cat "$tmp/krl.out")"
[ "$(cat "$tmp/ros.out")" = "$tmp/ros/ts_two_obstacles_joint_trajectory.yaml" ] || fail "ros printed $(cat "$tmp/ros.out")"
cmp -s "$tmp/result/trajectory.csv" "$tmp/csv/ts_two_obstacles.csv" || fail "csv is not a copy of trajectory.csv"

"$py" - "$tmp/result" "$tmp/krl/ts_two_obstacles.src" "$tmp/krl/ts_two_obstacles.dat" \
    "$tmp/ros/ts_two_obstacles_joint_trajectory.yaml" "$deploy/robots/kr15/kr15.urdf" <<'PY' || fail "parse-back"
import csv, math, re, sys
import yaml
result, src_path, dat_path, ros_path, urdf_path = sys.argv[1:]
rows = list(csv.DictReader(open(result + "/trajectory.csv")))
t = [float(r["t"]) for r in rows]
q = [[float(r[f"q{j}"]) for j in range(1, 7)] for r in rows]
qd = [[float(r[f"qd{j}"]) for j in range(1, 7)] for r in rows]
qdd = [[float(r[f"qdd{j}"]) for j in range(1, 7)] for r in rows]
urdf_names = re.findall(r'<joint name="(\w+)" type="revolute"', open(urdf_path).read())

# KUKA A1-A6 (degrees) -> URDF joints (radians), written out here from docs/robot.md's table.
def joints_from_axes(a):
    return [math.radians(v) for v in (-a[0], a[1], a[2] - 90.0, -a[3], a[4], a[5])]

# --- KRL: the .dat's E6AXIS points, the .src's motion sequence and TIME_BLOCK parts.
dat = open(dat_path).read()
points = {}
for name, body in re.findall(r"DECL E6AXIS (\w+)=\{([^}]*)\}", dat):
    fields = dict(item.split() for item in body.split(","))
    points[name] = [float(fields[f"A{j}"]) for j in range(1, 7)]
rows_of = {f"XP{k}": int(r) - 1 for k, r in re.findall(r"; XP(\d+): trajectory.csv row (\d+)", dat)}
assert dat.startswith("&ACCESS") and "DEFDAT ts_two_obstacles" in dat and dat.rstrip().endswith("ENDDAT")
src = open(src_path).read()
assert re.search(r"^DEF ts_two_obstacles\( \)$", src, re.M) and src.rstrip().endswith("END")
lines = [l.strip() for l in src.splitlines() if l.strip() and not l.strip().startswith(";")]
assert "PTP XP1" in lines, "no approach PTP to the start"
block = lines[lines.index("PTP_SPLINE") + 1:lines.index("ENDSPLINE")]
assert block[0] == "TIME_BLOCK START" and block[-1].startswith("TIME_BLOCK END =")
motions = [l.split()[1] for l in block if l.startswith("SPTP ")]
parts = [float(l.split("=")[1]) for l in block if l.startswith("TIME_BLOCK PART")]
total = float(block[-1].split("=")[1])
assert len(parts) == len(motions) and motions == [f"XP{k}" for k in range(2, len(points) + 1)]
assert set(points) == set(rows_of) and len(points) >= 10, len(points)
indices = [rows_of[f"XP{k}"] for k in range(1, len(points) + 1)]
assert indices[0] == 0 and indices[-1] == len(rows) - 1 and indices == sorted(set(indices))
worst = 0.0
for k, i in enumerate(indices, start=1):
    back = joints_from_axes(points[f"XP{k}"])
    worst = max(worst, max(abs(a - b) for a, b in zip(back, q[i])))
assert worst < 1e-6, f"KRL joints differ by {worst} rad"
assert abs(total - (t[-1] - t[0])) < 1e-6, (total, t[-1])
assert abs(sum(parts) - 100.0) < 1e-3, sum(parts)
for k in range(1, len(indices)):   # each part is the segment's share of the time
    share = 100.0 * (t[indices[k]] - t[indices[k - 1]]) / total
    assert abs(parts[k - 1] - share) < 1e-5, (k, parts[k - 1], share)
# every interval between points is at most the default 0.05 s plus one row
assert max(t[b] - t[a] for a, b in zip(indices, indices[1:])) <= 0.05 + (t[1] - t[0]) + 1e-9

# --- ROS: a trajectory_msgs/JointTrajectory in YAML.
msg = yaml.safe_load(open(ros_path))
assert msg["joint_names"] == urdf_names == [f"joint_{j}" for j in range(1, 7)], msg["joint_names"]
assert msg["header"]["frame_id"] == "base_link"
assert len(msg["points"]) == len(rows)
worst = 0.0
for p, ti, qi, qdi, qddi in zip(msg["points"], t, q, qd, qdd):
    for key, want in (("positions", qi), ("velocities", qdi), ("accelerations", qddi)):
        assert len(p[key]) == 6
        worst = max(worst, max(abs(a - b) for a, b in zip(p[key], want)))
    stamp = p["time_from_start"]
    assert 0 <= stamp["nsecs"] < 1_000_000_000 and isinstance(stamp["secs"], int)
    assert abs(stamp["secs"] + stamp["nsecs"] * 1e-9 - (ti - t[0])) < 1e-9
assert worst < 1e-6, f"ROS values differ by {worst}"
print(f"KRL: {len(points)} points; ROS: {len(msg['points'])} points; parse-back within 1e-6 rad")
PY

# An infeasible result: refused (exit 2, message), exported with --force.
cp -r "$tmp/result" "$tmp/infeasible"
"$py" - "$tmp/infeasible/result.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d["feasible"] = False; json.dump(d, open(sys.argv[1], "w"))
PY
set +e
err=$("$cli" export --result "$tmp/infeasible" --format krl --out "$tmp/refused" 2>&1 >/dev/null); rc=$?
set -e
[ "$rc" -eq 2 ] || fail "infeasible export exited $rc, expected 2"
echo "$err" | grep -q "infeasible" || fail "infeasible export message: $err"
[ ! -e "$tmp/refused/ts_two_obstacles.src" ] || fail "infeasible export wrote a program"
"$cli" export --result "$tmp/infeasible" --format ros --out "$tmp/forced" --force >/dev/null 2>&1 \
    || fail "--force did not export"
[ -s "$tmp/forced/ts_two_obstacles_joint_trajectory.yaml" ] || fail "--force wrote nothing"

expect_usage_error export --result "$tmp/none" --format krl
expect_usage_error export --result "$tmp/result" --format pdf
expect_usage_error export --result "$tmp/result"
expect_usage_error export --result "$tmp/result" --format krl --krl-interval 0 "${force[@]}"
expect_usage_error export --result "$tmp/result" --format krl --name 1bad "${force[@]}"
mkdir "$tmp/empty"
expect_usage_error export --result "$tmp/empty" --format csv
echo "export CLI: all checks passed"
