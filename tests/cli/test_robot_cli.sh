#!/usr/bin/env bash
# `trajswarm robot`: fk/ik JSON contracts, the round trip, exit codes for bad input.
# Usage: test_robot_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"

# FK at q = 0 is the notes' check point; JSON keys in the documented order.
out=$("$cli" robot fk --joints 0,0,0,0,0,0)
"$py" - "$out" <<'PY' || fail "fk at zero: $out"
import json, sys
d = json.loads(sys.argv[1])
assert list(d) == ["position", "quaternion", "manipulability"], list(d)
x, y, z = d["position"]
assert abs(x - 1.10) < 1e-12 and abs(y) < 1e-12 and abs(z + 0.065) < 1e-12, d
w, qx, qy, qz = d["quaternion"]
assert abs(w*w + qx*qx + qy*qy + qz*qz - 1) < 1e-12
assert d["manipulability"] < 1e-12   # q5 = 0 is singular
PY

# IK of FK(q) contains q, every solution reproduces the pose.
q="0.4,-1.2,0.3,0.8,-0.9,1.7"
pose=$("$cli" robot fk --joints "$q" | "$py" -c 'import json,sys; d=json.load(sys.stdin); print(",".join(repr(v) for v in d["position"]+d["quaternion"]))')
sols=$("$cli" robot ik --pose "$pose")
"$py" - "$sols" "$q" <<'PY' || fail "ik round trip: $sols"
import json, sys, math
sols = json.loads(sys.argv[1]); q = [float(v) for v in sys.argv[2].split(",")]
assert len(sols) >= 2, len(sols)
for s in sols:
    assert set(s) == {"joints", "branch"} and len(s["joints"]) == 6
    assert s["branch"].count("-") == 2
assert any(max(abs(a - b) for a, b in zip(s["joints"], q)) < 1e-9 for s in sols)
PY
while read -r s; do
    back=$("$cli" robot fk --joints "$s" | "$py" -c 'import json,sys; d=json.load(sys.stdin); print(",".join(repr(v) for v in d["position"]+d["quaternion"]))')
    "$py" - "$pose" "$back" <<'PY' || fail "solution $s does not reproduce the pose"
import sys
a = [float(v) for v in sys.argv[1].split(",")]; b = [float(v) for v in sys.argv[2].split(",")]
dot = abs(sum(x*y for x, y in zip(a[3:], b[3:])))
assert max(abs(x - y) for x, y in zip(a[:3], b[:3])) < 1e-9 and dot > 1 - 1e-12
PY
done < <("$py" -c 'import json,sys; [print(",".join(repr(v) for v in s["joints"])) for s in json.loads(sys.argv[1])]' "$sols")

# Unreachable: empty array on stdout, a message on stderr, exit 0.
set +e
out=$("$cli" robot ik --pose 5,0,0,1,0,0,0 2>/tmp/trajswarm_cli_err.$$); rc=$?
set -e
[ "$rc" -eq 0 ] || fail "unreachable pose exit code $rc"
[ "$out" = "[]" ] || fail "unreachable pose printed '$out'"
[ -s /tmp/trajswarm_cli_err.$$ ] || fail "unreachable pose: no message on stderr"
rm -f /tmp/trajswarm_cli_err.$$

# Malformed input: message on stderr, exit 2.
expect_usage_error robot fk --joints 0,1,2
expect_usage_error robot fk --joints 0,1,2,3,4,5,6
expect_usage_error robot fk --joints 0,1,2,nan,4,5
expect_usage_error robot fk --joints 0,1,2,inf,4,5
expect_usage_error robot fk --joints 0,1,2,x,4,5
expect_usage_error robot fk --joints ""
expect_usage_error robot ik --pose 1,0,0,0,0,0,0      # zero quaternion
expect_usage_error robot ik --pose 1,0,0,1,0,0        # six values
expect_usage_error robot ik --pose 1,0,0,1,0,0,nan
expect_usage_error robot fk
expect_usage_error robot fk --joints 0,0,0,0,0,0 --urdf /nonexistent.urdf
"$cli" robot info | grep -q "joint_6" || fail "info lists no joint_6"

# --tool: fk gives the TCP (the flange pose times the offset), and ik of that TCP pose gives the
# joints back; a TCP 0.2 m along the flange z axis of a tool pointing down is 0.2 m lower.
q=0.3,-0.8,0.4,0.2,0.9,-0.3
flange=$("$cli" robot fk --joints "$q")
tcp=$("$cli" robot fk --joints "$q" --tool 0,0,0.2)
/usr/bin/python3 - "$flange" "$tcp" <<'PY' || fail "fk --tool is not the flange pose times the TCP"
import json, sys
import numpy as np
f, t = json.loads(sys.argv[1]), json.loads(sys.argv[2])
w, x, y, z = f["quaternion"]
r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
              [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
              [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
expected = np.array(f["position"]) + r @ np.array([0, 0, 0.2])
assert np.abs(np.array(t["position"]) - expected).max() < 1e-12, (t["position"], expected)
assert np.abs(np.array(t["quaternion"]) - np.array(f["quaternion"])).max() < 1e-12
PY
pose=$(/usr/bin/python3 -c "import json,sys; t=json.loads(sys.argv[1]); print(','.join(repr(v) for v in t['position'] + t['quaternion']))" "$tcp")
"$cli" robot ik --pose "$pose" --tool 0,0,0.2 | /usr/bin/python3 -c "
import json, sys
want = [0.3, -0.8, 0.4, 0.2, 0.9, -0.3]
sols = json.load(sys.stdin)
assert any(max(abs(a - b) for a, b in zip(s['joints'], want)) < 1e-9 for s in sols), sols
" || fail "ik --tool does not give the joints back"
expect_usage_error robot fk --joints 0,0,0,0,0,0 --tool 0,0
expect_usage_error robot fk --joints 0,0,0,0,0,0 --tool 0,0,0.1,0,0,0,0
echo "robot CLI: all checks passed"
