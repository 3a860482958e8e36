#!/usr/bin/env bash
# The arm in the plots: the plot library's FK from the URDF against `trajswarm robot fk` and
# trajectory.csv, its closest approach against result.json's certified clearance, the convergence
# plot's evaluation ticks against history.csv, tool speed and jerk against known derivatives, the
# new PNGs (arm, jerk, tool speed, seeds), the spread-over-seeds table, and `plot --animate`'s GIF
# (exists, as many frames as stated).
# Usage: test_plot_arm_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
scenario="$deploy/scenarios/two_obstacles.yaml"

for run in ga:1 ga:2 sa:1; do
    a=${run%:*}; seed=${run#*:}
    "$cli" plan --in-process --scenario "$scenario" --algorithm "$a" --seed "$seed" \
        --max-evaluations 400 --threads 1 --out "$tmp/cmp/${a}_s$seed" >/dev/null 2>"$tmp/err" \
        || fail "plan $a seed $seed: $(cat "$tmp/err")"
done

# --- one result, with the animation --------------------------------------------------------------
"$cli" plot --result "$tmp/cmp/ga_s1" --animate --frames 6 >"$tmp/out" 2>"$tmp/err" \
    || fail "plot --animate: $(cat "$tmp/err")"
grep -qx "$tmp/cmp/ga_s1/arm_animation.gif (6 frames)" "$tmp/out" || fail "no animation line: $(cat "$tmp/out")"
for f in arm.png jerk.png tool_speed.png path_3d.png convergence.png; do
    grep -qx "$tmp/cmp/ga_s1/$f" "$tmp/out" || fail "plot did not list $f"
done
"$py" - "$tmp/cmp/ga_s1" <<'PY' || fail "PNGs / GIF"
import os, struct, sys
from PIL import Image
folder = sys.argv[1]
for name in ("arm.png", "jerk.png", "tool_speed.png"):
    path = os.path.join(folder, name)
    head = open(path, "rb").read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", path
    width, height = struct.unpack(">II", head[16:24])
    assert width >= 600 and height >= 400 and os.path.getsize(path) > 20000, (path, width, height)
gif = Image.open(os.path.join(folder, "arm_animation.gif"))
assert gif.format == "GIF" and gif.n_frames == 6, (gif.format, gif.n_frames)
assert gif.size[0] >= 300 and gif.size[1] >= 300, gif.size
PY

# --- the library: FK, closest approach, ticks, derivatives ----------------------------------------
"$py" - "$deploy" "$tmp/cmp/ga_s1" "$tmp/cmp/sa_s1" "$cli" <<'PY' || fail "plot library (arm)"
import json, os, subprocess, sys
import numpy as np
deploy, result_dir, sa_dir, cli = sys.argv[1:]
sys.path.insert(0, os.path.join(deploy, "tools"))
import trajswarm_plotlib as lib
import plot_result

arm = lib.ArmGeometry(os.path.join(deploy, "robots/kr15/kr15.urdf"))
assert arm.joint_names == [f"joint_{j}" for j in range(1, 7)] and len(arm.spheres) == 11
assert abs(arm.radii.max() - 0.372) < 1e-12 and abs(arm.radii.min() - 0.062) < 1e-12
# Flange position and orientation equal the C++ model's.
for q in ([0, 0, 0, 0, 0, 0], [0.4, -1.2, 0.3, 0.8, -0.9, 1.7], [-2.0, -0.3, -1.9, 3.0, 1.2, -4.0]):
    out = json.loads(subprocess.run([cli, "robot", "fk", "--joints", ",".join(map(repr, q))],
                                    check=True, capture_output=True, text=True).stdout)
    R, p = arm.fk(q)["flange"]
    assert np.allclose(p, out["position"], atol=1e-9), (q, p, out)
    assert np.allclose(R, lib.rotation_matrix(out["quaternion"]), atol=1e-9), q
# ... and the tool positions of trajectory.csv.
trajectory = lib.read_trajectory(result_dir)
for row in range(0, len(trajectory["t"]), 37):
    p = arm.fk(lib.joints_at(trajectory, row))["flange"][1]
    assert np.allclose(p, [trajectory[c][row] for c in "xyz"], atol=1e-9), row

# Closest approach over the rows vs the dense FCL re-check (other samples of the same path).
result = lib.read_result(result_dir)
scenario = lib.ScenarioInfo(os.path.join(deploy, "scenarios/two_obstacles.yaml"))
approach = lib.closest_approach(arm, trajectory, scenario.obstacles)
certified = result["certified_min_clearance_m"]
assert abs(approach["clearance"] - certified) < 2e-3, (approach["clearance"], certified)
assert approach["link"] == result["certification"]["clearance_link"], approach["link"]
assert approach["obstacle"] == result["certification"]["clearance_obstacle"]
gap = np.linalg.norm(approach["obstacle_point"] - approach["sphere_point"])
assert abs(gap - abs(approach["clearance"])) < 1e-9, (gap, approach["clearance"])
# Distances to each shape, by hand.
box = scenario.obstacles[1]
point, d = lib.obstacle_closest_point(box, box.position + box.rotation @ np.array([0.0, 0, 0.5]))
assert abs(d - (0.5 - box.size[2] / 2)) < 1e-12, d
_, d = lib.obstacle_closest_point(box, box.position)
assert abs(d + box.size.min() / 2) < 1e-12, d
pillar = scenario.obstacles[0]
_, d = lib.obstacle_closest_point(pillar, pillar.position + np.array([0.3, 0, 0]))
assert abs(d - 0.2) < 1e-12, d

# Convergence top axis: every tick label is history.csv's evaluation count at its iteration.
for folder in (result_dir, sa_dir):
    history = lib.read_history(folder)
    captured = {}
    saved = lib.save
    lib.save = lambda figure, path: captured.setdefault("figure", figure)
    try:
        plot_result.plot_convergence(history, lib.read_result(folder)["algorithm"], "t", "x.png")
    finally:
        lib.save = saved
    captured["figure"].canvas.draw()   # the secondary axis follows the main one at drawing
    ax = captured["figure"].axes[0]
    top = ax.child_axes[0]
    ticks = top.get_xticks()
    labels = [t.get_text() for t in top.get_xticklabels()]
    assert len(ticks) >= 3, ticks
    for x, label in zip(ticks, labels):
        count = float(label.replace(",", ""))
        at = np.interp(x, history["iteration"], history["evaluations"])
        assert abs(at - count) < 1e-6, (folder, x, label, at)
        assert history["evaluations"][0] <= count <= history["evaluations"][-1]
    assert np.allclose(top.get_xlim(), ax.get_xlim()), (top.get_xlim(), ax.get_xlim())
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    if "sa_s1" in folder:
        assert any("neighbours" in t for t in legend), legend   # SA has no population
labels = lib.evaluation_ticks([1, 2, 3, 4], [1, 17, 33, 49])
assert labels[1][0] == "10" and abs(labels[0][0] - (1 + 9 / 16)) < 1e-12, labels

# Tool speed and jerk against known derivatives.
t = np.linspace(0, 2, 401)
synthetic = {"t": t, "x": t ** 2, "y": 0 * t, "z": 0 * t}
for j in range(1, 7):
    synthetic[f"qdd{j}"] = j * t ** 2
assert np.allclose(lib.tool_speed(synthetic)[1:-1], 2 * t[1:-1], atol=1e-9)
jerk = lib.joint_jerk(synthetic)
assert np.allclose(jerk[1:-1, 2], 3 * 2 * t[1:-1], atol=1e-9)
assert plot_result.animation_rows(412, 6) == [0, 82, 164, 247, 329, 411]
PY

# --- comparison over seeds ----------------------------------------------------------------------
"$cli" plot --comparison "$tmp/cmp" >"$tmp/out" 2>"$tmp/err" || fail "plot --comparison: $(cat "$tmp/err")"
grep -qx "$tmp/cmp/seeds.png" "$tmp/out" || fail "no seeds.png"
"$py" - "$tmp/cmp" <<'PY' || fail "spread table"
import json, os, statistics, sys
folder = sys.argv[1]
text = open(os.path.join(folder, "comparison.md")).read()
section = text.split("## Spread over seeds", 1)[1]
rows = {r.split("|")[1].strip(): [c.strip() for c in r.strip().strip("|").split("|")]
        for r in section.splitlines() if r.startswith("| ") and "---" not in r and "algorithm" not in r}
costs = [json.load(open(os.path.join(folder, d, "result.json")))["cost"]["total"]
         for d in ("ga_s1", "ga_s2")]
ga = rows["ga"]
assert ga[1] == "1, 2", ga
assert ga[3] == f"{statistics.median(costs):.4g}" and ga[4] == f"{min(costs):.4g}" \
    and ga[5] == f"{max(costs):.4g}", (ga, costs)
assert rows["sa"][1] == "1", rows["sa"]
PY

expect_usage_error plot --comparison "$tmp/cmp" --animate
expect_usage_error plot --result "$tmp/cmp/ga_s1" --animate --frames 1
echo "plot arm CLI: all checks passed"
