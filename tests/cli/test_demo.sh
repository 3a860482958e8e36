#!/usr/bin/env bash
# A reduced demo (small budget, its own DDS domain, 231): coordinator + 2 workers + the DDS client on
# the three scenarios with GA, PSO and SA; checks that every file exists and parses (PNG header,
# CSV columns, JSON fields, comparison tables) and that the demo left no process behind.
set -euo pipefail
cli="$1"
deploy="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
DEMO_SKIP_SETUP=1 TRAJSWARM_CLI="$cli" DEMO_OUT="$tmp/out" DEMO_MAX_EVALUATIONS=400 \
    DEMO_DOMAIN=231 bash "$deploy/demo.sh" >"$tmp/demo.log" 2>&1 || {
    tail -50 "$tmp/demo.log"; echo "FAIL: demo exited non-zero" >&2; exit 1; }
if pgrep -f "trajswarm (coordinator|worker) --domain 231" >/dev/null; then
    echo "FAIL: the demo left processes running" >&2; exit 1
fi
/usr/bin/python3 - "$tmp/out" <<'PY'
import csv, json, sys, pathlib
out = pathlib.Path(sys.argv[1])
columns = (["t"] + [f"q{i}" for i in range(1, 7)] + [f"qd{i}" for i in range(1, 7)]
           + [f"qdd{i}" for i in range(1, 7)] + ["x", "y", "z", "qw", "qx", "qy", "qz"])
def png(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert len(data) > 10000, f"{path} is suspiciously small"
for scenario in ("free", "one_obstacle", "two_obstacles"):
    for algorithm in ("ga", "pso", "sa"):
        d = out / scenario / algorithm
        with open(d / "trajectory.csv") as f:
            rows = list(csv.reader(f))
        assert rows[0] == columns, rows[0]
        assert len(rows) > 10 and all(len(r) == len(columns) for r in rows[1:])
        float(rows[-1][0])
        with open(d / "history.csv") as f:
            history = list(csv.reader(f))
        assert history[0] == ["iteration", "evaluations", "best_cost", "mean_cost"], history[0]
        assert len(history) > 1
        result = json.load(open(d / "result.json"))
        for key in ("scenario", "algorithm", "seed", "cost", "x", "nurbs", "evaluations"):
            assert key in result, f"{d}/result.json lacks {key}"
        assert result["algorithm"] == algorithm
        for name in ("path_3d", "path_xy", "quaternions", "joints", "velocities", "accelerations",
                     "convergence"):
            png(d / f"{name}.png")
    png(out / scenario / "convergence.png")
    table = (out / scenario / "comparison.md").read_text()
    for algorithm in ("ga", "pso", "sa"):
        assert f"| {algorithm} " in table or f"| {algorithm}|" in table, table
print("demo outputs: all files present and parseable")
PY
