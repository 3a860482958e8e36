#!/usr/bin/env bash
# The independent checker must catch what it claims to: a planned result is confirmed, and each
# kind of damage to its trajectory.csv (a row past a limit, a 2 pi jump, a missed goal, a path
# through an obstacle) makes it fail while result.json still says feasible.
set -euo pipefail
cli="$1"
deploy="$2"
check="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/check_trajectory.py"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
scenario="$deploy/scenarios/two_obstacles.yaml"
"$cli" plan --in-process --threads 1 --scenario "$scenario" --algorithm pso --seed 2 \
    --max-evaluations 6000 --out "$work/ok" >/dev/null 2>&1
/usr/bin/python3 "$check" "$scenario" "$work/ok"

damage() {  # name, python expression applied to the rows (list of lists of floats)
    rm -rf "$work/$1"
    cp -r "$work/ok" "$work/$1"
    /usr/bin/python3 - "$work/$1/trajectory.csv" "$2" <<'PY'
import csv, sys
path, expr = sys.argv[1], sys.argv[2]
with open(path) as f:
    rows = list(csv.reader(f))
header, data = rows[0], [[float(v) for v in r] for r in rows[1:]]
col = {n: i for i, n in enumerate(header)}
exec(expr)
with open(path, "w") as f:
    f.write(",".join(header) + "\n")
    for r in data:
        f.write(",".join("%.17g" % v for v in r) + "\n")
PY
    if /usr/bin/python3 "$check" "$scenario" "$work/$1"; then
        echo "FAIL: the checker confirmed a trajectory damaged by: $1" >&2
        exit 1
    fi
    echo "caught: $1"
}
damage past_limit 'data[len(data)//2][col["q1"]] = 3.3'
damage wrapped_joint 'import math
for r in data[len(data)//2:]: r[col["q6"]] += 2 * math.pi'
damage missed_goal 'data[-1][col["q1"]] += 0.003'
damage through_crate 'data[:] = [data[0], data[-1]]; data[1][col["t"]] = 0.004'
echo "check_trajectory: 4 of 4 damages caught"
