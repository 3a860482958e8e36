#!/usr/bin/env bash
# Runs the comparison behind docs/results.md: 3 scenarios x 3 algorithms x 10 seeds, each with
# the planner's defaults and a budget of 20,000 evaluations, into out/results/SCENARIO/ALGORITHM/
# seedN/, then writes docs/results.md from their result.json files.
#
# Usage: deploy/make_results.sh [TRAJSWARM_BINARY]
#   TRAJSWARM_BINARY  default: build/services/trajswarm
#   THREADS=N         evaluation threads per run (default 2; results do not depend on it)
#   SEEDS="1 2 ..."   seeds (default 1..10)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
cli=${1:-build/services/trajswarm}
threads=${THREADS:-2}
seeds=${SEEDS:-"1 2 3 4 5 6 7 8 9 10"}
evaluations=20000
out=out/results
[ -x "$cli" ] || { echo "make_results.sh: no trajswarm binary at '$cli'" >&2; exit 2; }

rm -rf "$out"
for scenario in free one_obstacle two_obstacles; do
    for algorithm in ga pso sa; do
        for seed in $seeds; do
            dir="$out/$scenario/$algorithm/seed$seed"
            mkdir -p "$dir"
            "$cli" plan --in-process --scenario "deploy/scenarios/$scenario.yaml" \
                --algorithm "$algorithm" --seed "$seed" --threads "$threads" \
                --max-evaluations "$evaluations" --out "$dir" >"$dir/summary.json" 2>"$dir/log.txt"
            echo "$scenario $algorithm seed $seed: $(cat "$dir/summary.json")"
        done
    done
done

# Any build of the same sources gives the same numbers (apart from timings): name the script only.
command="deploy/make_results.sh"
[ "$threads" = 2 ] || command="THREADS=$threads $command"
[ "$seeds" = "1 2 3 4 5 6 7 8 9 10" ] || command="SEEDS=\"$seeds\" $command"
/usr/bin/python3 deploy/tools/results_table.py "$out" --command "$command" >docs/results.md
echo "wrote docs/results.md"
