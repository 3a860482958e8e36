#!/usr/bin/env bash
# `trajswarm robot`: info in radians (and --degrees), the KUKA A1-A6 mapping of the shipped KR15
# (kr15_kuka.yaml) checked against the DH table's own geometry, fk/ik --kuka round trips.
# Usage: test_robot_kuka_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"

# info: radians by default, degrees on request; the same limits both ways.
"$cli" robot info > "$tmp/rad.txt"
"$cli" robot info --degrees > "$tmp/deg.txt"
"$py" - "$tmp/rad.txt" "$tmp/deg.txt" <<'PY' || fail "robot info units"
import math, sys
def rows(path):
    lines = open(path).read().splitlines()
    return lines[1], {l.split()[0]: [float(v) for v in l.split()[1:5]] for l in lines[2:8]}
h_rad, rad = rows(sys.argv[1]); h_deg, deg = rows(sys.argv[2])
assert "lower(rad)" in h_rad and "vel(rad/s)" in h_rad and "acc(rad/s^2)" in h_rad, h_rad
assert "lower(deg)" in h_deg and "acc(deg/s^2)" in h_deg, h_deg
# KR 16-2 limits mapped to the model: A1 +-185 deg, theta2 [-155, 35], theta3 [-220, 64].
assert abs(rad["joint_1"][1] - math.radians(185)) < 1e-4, rad["joint_1"]
assert abs(rad["joint_3"][0] - math.radians(-220)) < 1e-4, rad["joint_3"]
assert abs(rad["joint_6"][2] - math.radians(615)) < 1e-4, rad["joint_6"]
for name in rad:
    for r, d in zip(rad[name], deg[name]):
        assert abs(math.degrees(r) - d) < 0.2, (name, r, d)
PY
grep -q "KUKA axes (.*kr15_kuka.yaml): joint_1 = -A1, joint_2 = A2, joint_3 = A3 - 90 deg, joint_4 = -A4, joint_5 = A5, joint_6 = A6" "$tmp/rad.txt" \
    || fail "robot info does not show the KUKA mapping: $(cat "$tmp/rad.txt")"

# The signs of axes 4-6, checked independently of the mapping file: at KUKA's HOME
# (A1 0, A2 -90, A3 90, A4 0, A5 0, A6 0) the forearm points along +x; KUKA's A4 and A6 turn about
# the forearm pointing back at the robot (-x) and A5 about +y (ROS-Industrial's KUKA axes). A small
# positive A4 must therefore turn the flange about -x, a positive A5 about +y, a positive A6 about -x.
home="0,-90,90,0,0,0"
"$py" - "$cli" "$home" <<'PY' || fail "KUKA axis directions"
import json, math, subprocess, sys
cli, home = sys.argv[1], [float(v) for v in sys.argv[2].split(",")]
def fk(axes):
    out = subprocess.run([cli, "robot", "fk", "--kuka", "--joints", ",".join(map(repr, axes))],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)
def rotation(q):
    w, x, y, z = q
    return [[1 - 2*(y*y + z*z), 2*(x*y - w*z), 2*(x*z + w*y)],
            [2*(x*y + w*z), 1 - 2*(x*x + z*z), 2*(y*z - w*x)],
            [2*(x*z - w*y), 2*(y*z + w*x), 1 - 2*(x*x + y*y)]]
def matmul(a, b): return [[sum(a[i][k]*b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def transpose(a): return [list(r) for r in zip(*a)]
h = fk(home)
assert max(abs(a - b) for a, b in zip(h["position"], [1.04, 0, 1.475])) < 1e-9, h   # notes' check
R0 = rotation(h["quaternion"])
assert abs(R0[0][2] - 1) < 1e-9, R0   # flange z along +x at HOME
expected = {3: (-1, 0, 0), 4: (0, 1, 0), 5: (-1, 0, 0)}
for k, axis in expected.items():
    axes = list(home); axes[k] += 1.0   # one degree
    R1 = rotation(fk(axes)["quaternion"])
    D = matmul(R1, transpose(R0))     # world-frame rotation from HOME to the moved pose
    w = [D[2][1] - D[1][2], D[0][2] - D[2][0], D[1][0] - D[0][1]]   # 2 sin(angle) * axis
    n = math.sqrt(sum(v*v for v in w)); w = [v / n for v in w]
    assert max(abs(a - b) for a, b in zip(w, axis)) < 1e-6, (f"A{k+1}", w, axis)
    assert abs(math.degrees(math.asin(n / 2)) - 1.0) < 1e-6
# A1 turns about -z, A2 and A3 about +y (positive A2 lowers the upper arm forward).
for k, axis in {0: (0, 0, -1), 1: (0, 1, 0), 2: (0, 1, 0)}.items():
    axes = list(home); axes[k] += 1.0
    D = matmul(rotation(fk(axes)["quaternion"]), transpose(R0))
    w = [D[2][1] - D[1][2], D[0][2] - D[2][0], D[1][0] - D[0][1]]
    n = math.sqrt(sum(v*v for v in w)); w = [v / n for v in w]
    assert max(abs(a - b) for a, b in zip(w, axis)) < 1e-6, (f"A{k+1}", w, axis)
PY

# fk --kuka equals fk of the mapped joints; ik --kuka contains the axes it came from.
axes="23.5,-70.25,110.75,40.5,-35.25,80.125"
q=$("$py" -c 'import math,sys; a=[float(v) for v in sys.argv[1].split(",")]; q=[-a[0],a[1],a[2]-90,-a[3],a[4],a[5]]; print(",".join(repr(math.radians(v)) for v in q))' "$axes")
[ "$("$cli" robot fk --kuka --joints "$axes")" = "$("$cli" robot fk --joints "$q")" ] \
    || fail "fk --kuka differs from fk of the mapped joints"
pose=$("$cli" robot fk --kuka --joints "$axes" | "$py" -c 'import json,sys; d=json.load(sys.stdin); print(",".join(repr(v) for v in d["position"]+d["quaternion"]))')
sols=$("$cli" robot ik --kuka --pose "$pose")
"$py" - "$sols" "$axes" <<'PY' || fail "ik --kuka round trip: $sols"
import json, sys
sols = json.loads(sys.argv[1]); axes = [float(v) for v in sys.argv[2].split(",")]
assert sols and all(set(s) == {"axes_deg", "branch"} for s in sols), sols[:1]
best = min(max(abs(a - b) for a, b in zip(s["axes_deg"], axes)) for s in sols)
assert best < 1e-7, best   # degrees
PY
while read -r s; do
    back=$("$cli" robot fk --kuka --joints "$s" | "$py" -c 'import json,sys; d=json.load(sys.stdin); print(",".join(repr(v) for v in d["position"]+d["quaternion"]))')
    "$py" - "$pose" "$back" <<'PY' || fail "KUKA solution $s does not reproduce the pose"
import sys
a = [float(v) for v in sys.argv[1].split(",")]; b = [float(v) for v in sys.argv[2].split(",")]
assert max(abs(x - y) for x, y in zip(a[:3], b[:3])) < 1e-9
assert abs(sum(x*y for x, y in zip(a[3:], b[3:]))) > 1 - 1e-12
PY
done < <("$py" -c 'import json,sys; [print(",".join(repr(v) for v in s["axes_deg"])) for s in json.loads(sys.argv[1])]' "$sols")

# A mapping file that does not fit the robot: exit 2 with a message naming the problem.
expect_usage_error() {
    local pattern="$1"; shift
    set +e
    err=$("$cli" "$@" 2>&1 >/dev/null); rc=$?
    set -e
    [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2"
    echo "$err" | grep -q "$pattern" || fail "'$*': message '$err' lacks '$pattern'"
}
sed 's/joint: joint_5/joint: joint_9/' "$deploy/robots/kr15/kr15_kuka.yaml" > "$tmp/bad_joint.yaml"
expect_usage_error "joint 'joint_9'" robot fk --kuka --kuka-map "$tmp/bad_joint.yaml" --joints 0,0,0,0,0,0
sed 's/sign: -1, offset_deg: 0}/sign: -2, offset_deg: 0}/' "$deploy/robots/kr15/kr15_kuka.yaml" > "$tmp/bad_sign.yaml"
expect_usage_error "sign must be 1 or -1" robot fk --kuka --kuka-map "$tmp/bad_sign.yaml" --joints 0,0,0,0,0,0
expect_usage_error "no such file" robot ik --kuka --kuka-map "$tmp/none.yaml" --pose 1,0,1,1,0,0,0
expect_usage_error "expected 6 values" robot fk --kuka --joints 0,-90,90
echo "robot KUKA CLI: all checks passed"
