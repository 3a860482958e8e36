#!/usr/bin/env bash
# The README's demo: installs what is missing, builds, then shows the robot model and its
# kinematics (IK round trip), evaluates the default initial path of every shipped scenario, and
# plans each scenario in-process, writing results under out/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/setup.sh"
cli="${BUILD_DIR:-$root/build}/services/trajswarm"
out="$root/out"
mkdir -p "$out"

echo "== robot model =="
"$cli" robot info

echo "== IK round trip: FK(q) -> IK -> every solution =="
q="0.4,-1.2,0.3,0.8,-0.9,1.7"
pose_json=$("$cli" robot fk --joints "$q")
echo "fk($q) = $pose_json"
pose=$(/usr/bin/python3 -c 'import json,sys; d=json.loads(sys.argv[1]); print(",".join(repr(v) for v in d["position"]+d["quaternion"]))' "$pose_json")
"$cli" robot ik --pose "$pose" | /usr/bin/python3 -c '
import json, sys
sols = json.load(sys.stdin)
print(f"{len(sols)} solutions:")
for s in sols:
    print("  %-16s %s" % (s["branch"], " ".join("%8.4f" % v for v in s["joints"])))'

for scenario in free one_obstacle two_obstacles; do
    file="$root/deploy/scenarios/$scenario.yaml"
    [ -f "$file" ] || continue
    echo "== $scenario: cost of the default initial path =="
    "$cli" evaluate --scenario "$file" --initial | tee "$out/${scenario}_initial_cost.json"
done

if "$cli" plan --help 2>/dev/null | grep -q -- "--in-process"; then
    for scenario in free one_obstacle two_obstacles; do
        for algorithm in ga pso sa; do
            echo "== plan $scenario with $algorithm (in-process) =="
            "$cli" plan --in-process --scenario "$root/deploy/scenarios/$scenario.yaml" \
                --algorithm "$algorithm" --seed 1 --out "$out/$scenario/$algorithm"
        done
    done
fi
echo "demo: outputs in $out"
