#!/usr/bin/env bash
# `trajswarm plot`: the PNGs of one result, the comparison of three algorithms (PNGs and the
# markdown table checked against result.json), the plot library's readers against the shipped
# files, and the exit-2 cases. Results come from `trajswarm plan` with a small budget; if this
# build has no plan command, from a synthetic result written here to the files' format.
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
scenario="$deploy/scenarios/two_obstacles.yaml"

# A synthetic result in the documented format: a path from the start over the obstacles to the
# goal, smooth joints between the documented start/via/goal configurations.
write_synthetic_result() {  # DIR ALGORITHM SEED SCENARIO_FILE
    "$py" - "$@" <<'PY'
import json, os, sys
import numpy as np
out, algorithm, seed, scenario = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
os.makedirs(out, exist_ok=True)
duration = 2.0 + 0.1 * seed
t = np.arange(0.0, duration + 1e-9, 1 / 250.0)
s = (0.5 - 0.5 * np.cos(np.pi * t / duration))[:, None]
def through(a, b, c):
    a, b, c = (np.array(v, float) for v in (a, b, c))
    return np.where(s < 0.5, a + (b - a) * 2 * s, b + (c - b) * (2 * s - 1))
xyz = through([0.8991, -0.6978, 0.3995], [1.2, 0.0, 0.7], [0.9, 0.7, 0.4])
xyz[:, 2] += 0.5 * np.sin(2 * np.pi * s[:, 0]) ** 2
q = through([-0.66, -0.65, 0.35, 0, 0.30, 0.66], [0, -0.923, 0.205, 0, 0.718, 0],
            [0.661, -0.649, 0.346, 0, 0.303, -0.661])
qd = np.gradient(q, t, axis=0)
qdd = np.gradient(qd, t, axis=0)
quat = np.tile([0.0, 1.0, 0.0, 0.0], (len(t), 1))
quat[1::2] *= -1  # w = 0: both signs are the same rotation, as a w >= 0 writer may produce
columns = (["t"] + [f"{p}{j}" for p in ("q", "qd", "qdd") for j in range(1, 7)]
           + ["x", "y", "z", "qw", "qx", "qy", "qz"])
np.savetxt(os.path.join(out, "trajectory.csv"), np.column_stack([t, q, qd, qdd, xyz, quat]),
           delimiter=",", header=",".join(columns), comments="", fmt="%.17g")
iterations = np.arange(1, 41)
best = 3 + 500 * np.exp(-iterations / 6.0)
with open(os.path.join(out, "history.csv"), "w") as f:
    f.write("iteration,evaluations,best_cost,mean_cost\n")
    for i, b in zip(iterations, best):
        f.write(f"{i},{40 * i},{b!r},{20 * b!r}\n")
json.dump({"scenario": "two_obstacles", "scenario_file": scenario, "algorithm": algorithm,
           "parameters": {}, "seed": seed, "iterations": 40, "evaluations": 1600,
           "evaluations_to_first_feasible": None, "wall_seconds": 0.5, "feasible": False,
           "cost": {"total": float(best[-1]), "feasible": False,
                    "criteria": {"execution_time_s": duration, "joint_distance_rad": 3.0,
                                 "cartesian_length_m": 2.0, "singularity": 0.0,
                                 "obstacle": 0.0}},
           "execution_time_s": duration, "min_clearance_m": -0.01, "min_manipulability": 0.1,
           "certified_min_clearance_m": -0.02, "trajectory": {"exported_duration_s": duration},
           "nurbs": {"degree": 3, "control_points": xyz[::50].tolist()}, "x": [0.0] * 33},
          open(os.path.join(out, "result.json"), "w"), indent=2)
PY
}

# --- results: plan if this build has it, else synthetic -------------------------------------
mkdir -p "$tmp/two_obstacles"
if "$cli" plan --help >/dev/null 2>&1; then
    source_kind=plan
    for a in ga pso sa; do
        "$cli" plan --in-process --scenario "$scenario" --algorithm "$a" --seed 1 \
            --max-evaluations 400 --threads 1 --out "$tmp/two_obstacles/$a" \
            >/dev/null 2>"$tmp/err" || [ $? -eq 3 ] || fail "plan $a: $(cat "$tmp/err")"
    done
else
    source_kind=synthetic
    for a in ga pso sa; do write_synthetic_result "$tmp/two_obstacles/$a" "$a" 1 "$scenario"; done
fi

# PNG signature, IHDR size and a file size that rules out an empty canvas.
check_pngs() {  # DIR NAME...
    "$py" - "$@" <<'PY' || fail "PNG check in $1"
import os, struct, sys
folder, names = sys.argv[1], sys.argv[2:]
for name in names:
    path = os.path.join(folder, name)
    assert os.path.isfile(path), f"missing {path}"
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    assert head[12:16] == b"IHDR", f"{path}: no IHDR"
    width, height = struct.unpack(">II", head[16:24])
    assert width >= 600 and height >= 400, f"{path}: {width} x {height}"
    assert os.path.getsize(path) > 20000, f"{path}: only {os.path.getsize(path)} bytes"
PY
}
result_pngs="path_3d.png path_xy.png quaternions.png joints.png velocities.png accelerations.png"
result_pngs="$result_pngs convergence.png"

# --- one result -------------------------------------------------------------------------------
"$cli" plot --result "$tmp/two_obstacles/ga" >"$tmp/out" 2>"$tmp/err" \
    || fail "plot --result: $(cat "$tmp/err")"
# shellcheck disable=SC2086
check_pngs "$tmp/two_obstacles/ga" $result_pngs
for f in $result_pngs; do
    grep -qx "$tmp/two_obstacles/ga/$f" "$tmp/out" || fail "plot --result did not list $f"
done
grep -q "warning" "$tmp/err" && fail "plot --result warned: $(cat "$tmp/err")"

# --out writes elsewhere and leaves the result folder alone.
"$cli" plot --result "$tmp/two_obstacles/pso" --out "$tmp/pso_plots" >/dev/null 2>"$tmp/err" \
    || fail "plot --out: $(cat "$tmp/err")"
# shellcheck disable=SC2086
check_pngs "$tmp/pso_plots" $result_pngs
[ ! -e "$tmp/two_obstacles/pso/joints.png" ] || fail "--out also wrote into the result folder"

# --- comparison -------------------------------------------------------------------------------
"$cli" plot --comparison "$tmp/two_obstacles" >"$tmp/out" 2>"$tmp/err" \
    || fail "plot --comparison: $(cat "$tmp/err")"
check_pngs "$tmp/two_obstacles" convergence.png path_3d.png path_xy.png
"$py" - "$tmp/two_obstacles" <<'PY' || fail "comparison.md"
import json, os, sys
folder = sys.argv[1]
# The per-run table; the spread over seeds follows it (tests/cli/test_plot_arm_cli.sh).
lines = open(os.path.join(folder, "comparison.md")).read().split("## Spread over seeds")[0].splitlines()
rows = [l for l in lines if l.startswith("| ")]
header = [c.strip() for c in rows[0].strip("|").split("|")]
assert set(rows[1].replace("|", "").split()) <= {"---", "---:"}, rows[1]
expected = ["algorithm", "final cost", "feasible", "execution time, optimisation (s)",
            "execution time, exported (s)", "joint distance (rad)", "Cartesian length (m)",
            "min manipulability", "min clearance, optimisation (m)",
            "min clearance, certified (m)", "evaluations", "evaluations to first feasible",
            "wall time (s)"]
assert header == expected, header
body = {r.strip("|").split("|")[0].strip(): [c.strip() for c in r.strip("|").split("|")]
        for r in rows[2:]}
assert list(body) == ["ga", "pso", "sa"], list(body)
for algorithm, cells in body.items():
    assert len(cells) == len(expected), cells
    r = json.load(open(os.path.join(folder, algorithm, "result.json")))
    cell = dict(zip(expected, cells))
    assert cell["final cost"] == f"{r['cost']['total']:.4g}", (cell["final cost"], r["cost"])
    assert cell["feasible"] == ("yes" if r["feasible"] else "no")
    assert cell["evaluations"] == str(r["evaluations"])
    first = r["evaluations_to_first_feasible"]
    assert cell["evaluations to first feasible"] == ("never" if first is None else str(first))
    assert cell["min clearance, certified (m)"] == f"{r['certified_min_clearance_m']:.4g}"
    assert cell["execution time, exported (s)"] == \
        f"{r['trajectory']['exported_duration_s']:.4g}"
    assert cell["joint distance (rad)"] == f"{r['cost']['criteria']['joint_distance_rad']:.4g}"
PY

# --- the plot library against the shipped robot and scenario ----------------------------------
"$py" - "$deploy" "$tmp/two_obstacles/ga" <<'PY' || fail "plot library"
import math, os, sys
import numpy as np
deploy, result_dir = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(deploy, "tools"))
import trajswarm_plotlib as lib
limits = lib.read_joint_limits(os.path.join(deploy, "robots/kr15/kr15.urdf"),
                               os.path.join(deploy, "robots/kr15/kr15_limits.yaml"))
assert limits.names == [f"joint_{j}" for j in range(1, 7)], limits.names
assert limits.lower[1] == -2.705260340591211 and limits.upper[2] == 1.1170107212763709
assert limits.velocity[5] == 10.733774899765245
assert list(limits.acceleration) == [5.5, 5.5, 5.5, 14.0, 14.0, 27.0]
no_file = lib.read_joint_limits(os.path.join(deploy, "robots/kr15/kr15.urdf"))
assert np.allclose(no_file.acceleration, 2 * no_file.velocity)

scenario = lib.ScenarioInfo(os.path.join(deploy, "scenarios/two_obstacles.yaml"))
assert [o.name for o in scenario.obstacles] == ["pillar", "crate"]
assert [v.label for v in scenario.vias] == ["transfer"]
pillar, crate = scenario.obstacles
# Top view of the crate: the four corners of a 0.25 m square turned 0.3 rad about z.
hull = lib.convex_hull(crate.outline_points()[:, :2])
c, s = math.cos(0.3), math.sin(0.3)
corners = [(1.05 + c * u - s * v, 0.35 + s * u + c * v)
           for u, v in ((-0.125, -0.125), (0.125, -0.125), (0.125, 0.125), (-0.125, 0.125))]
assert len(hull) == 4, hull
for corner in corners:
    assert min(math.dist(corner, h) for h in hull) < 1e-9, (corner, hull)
# Front view (y-z) of the vertical pillar: the rectangle |y + 0.35| <= 0.1, 0 <= z <= 0.65.
side = lib.convex_hull(pillar.outline_points()[:, 1:])
assert abs(side[:, 0].min() + 0.45) < 1e-3 and abs(side[:, 0].max() + 0.25) < 1e-3, side
assert abs(side[:, 1].min()) < 1e-12 and abs(side[:, 1].max() - 0.65) < 1e-12, side
# Top view of the pillar: a circle of radius 0.1 about (1.05, -0.35).
top = lib.convex_hull(pillar.outline_points()[:, :2])
assert np.allclose(np.hypot(top[:, 0] - 1.05, top[:, 1] + 0.35), 0.1)

result = lib.read_result(result_dir)
summary = lib.summarise(result, result_dir, lib.read_trajectory(result_dir))
assert summary["cost"] == result["cost"]["total"] and summary["algorithm"] == "ga"
assert lib.lookup({"a": {"b": None}, "c": 2}, "a.b", "c") == 2  # null falls through
assert lib.format_number(0.123456) == "0.1235" and lib.format_number(None) == "n/a"

import plot_result
# Sign-flipped quaternion rows (w = 0 written both ways) become one continuous curve.
rows = np.tile([0.0, 1.0, 0.0, 0.0], (5, 1)) * np.array([1, -1, 1, -1, -1])[:, None]
q, flips = plot_result.continuous_quaternions(dict(zip(("qw", "qx", "qy", "qz"), rows.T)))
assert flips == 3 and np.allclose(q, [0, 1, 0, 0]), (flips, q)
PY

# --- a result without its scenario path: --scenario supplies it --------------------------------
write_synthetic_result "$tmp/lost/sa" sa 2 /nonexistent/two_obstacles.yaml
"$cli" plot --result "$tmp/lost/sa" >/dev/null 2>"$tmp/err" \
    || fail "plot without scenario: $(cat "$tmp/err")"
grep -q "no scenario file" "$tmp/err" || fail "no warning without a scenario: $(cat "$tmp/err")"
"$cli" plot --result "$tmp/lost/sa" --scenario "$scenario" >/dev/null 2>"$tmp/err" \
    || fail "plot --scenario: $(cat "$tmp/err")"
grep -q "warning" "$tmp/err" && fail "plot --scenario warned: $(cat "$tmp/err")"
# shellcheck disable=SC2086
check_pngs "$tmp/lost/sa" $result_pngs

# --- exit code 2 with a message ---------------------------------------------------------------
mkdir -p "$tmp/empty" "$tmp/broken"
cp "$tmp/two_obstacles/ga/result.json" "$tmp/two_obstacles/ga/history.csv" "$tmp/broken/"
printf 't,q1\n0,1\n' > "$tmp/broken/trajectory.csv"
expect_usage_error plot
expect_usage_error plot --result "$tmp/missing"
expect_usage_error plot --result "$tmp/empty"
grep -q "trajectory.csv" "$tmp/err" || fail "empty dir message: $(cat "$tmp/err")"
expect_usage_error plot --result "$tmp/two_obstacles/ga/result.json"
expect_usage_error plot --result "$tmp/broken"
grep -q "lacks column" "$tmp/err" || fail "broken CSV message: $(cat "$tmp/err")"
expect_usage_error plot --result "$tmp/two_obstacles/ga" --scenario "$tmp/missing.yaml"
expect_usage_error plot --result "$tmp/two_obstacles/ga" --comparison "$tmp/two_obstacles"
expect_usage_error plot --comparison "$tmp/empty"
expect_usage_error plot --comparison "$tmp/missing"
echo "plot CLI ($source_kind results): all checks passed"
