#!/usr/bin/env bash
# The README's demo: installs what is missing and builds (deploy/setup.sh), starts a coordinator
# and 2 workers on loopback (DDS over shared memory + UDP on 127.0.0.1 only), runs GA, PSO and SA
# on the three shipped scenarios through the DDS client, and writes under out/ every result, the
# plots of each result, and per scenario the convergence chart, the overlaid paths and the
# comparison table (out/<scenario>/comparison.md). Stops every process it started, also when
# interrupted.
#
# Environment (all optional):
#   DEMO_OUT=dir               output folder (default: out/ in the repository)
#   DEMO_MAX_EVALUATIONS=n     budget per plan (default: 20000)
#   DEMO_DOMAIN=n              DDS domain (default: 42)
#   DEMO_SEED=n                seed of every plan (default: 1)
#   DEMO_SKIP_SETUP=1          do not run deploy/setup.sh (the tests use this)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The demo needs only the trajswarm binary: tests and benchmarks are built by deploy/test.sh.
[ "${DEMO_SKIP_SETUP:-0}" = 1 ] || BUILD_TARGETS="${BUILD_TARGETS:-trajswarm}" "$root/deploy/setup.sh"
cli="${TRAJSWARM_CLI:-${BUILD_DIR:-$root/build}/services/trajswarm}"
out="${DEMO_OUT:-$root/out}"
budget="${DEMO_MAX_EVALUATIONS:-20000}"
domain="${DEMO_DOMAIN:-42}"
seed="${DEMO_SEED:-1}"
scenarios=(free one_obstacle two_obstacles)
algorithms=(ga pso sa)
mkdir -p "$out"
log="$out/logs"
mkdir -p "$log"

pids=()
cleanup() {
    local status=$?
    for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
    for pid in "${pids[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -KILL "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
    fastdds shm clean >/dev/null 2>&1 || true
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

echo "demo: coordinator + 2 workers on DDS domain $domain (loopback only), logs in $log"
"$cli" coordinator --domain "$domain" --state-dir "$out/coordinator-state" >"$log/coordinator.log" 2>&1 &
pids+=($!)
for w in 1 2; do
    "$cli" worker --domain "$domain" --threads 1 --name "demo-worker-$w" >"$log/worker-$w.log" 2>&1 &
    pids+=($!)
done

start=$(date +%s)
for scenario in "${scenarios[@]}"; do
    for algorithm in "${algorithms[@]}"; do
        dir="$out/$scenario/$algorithm"
        mkdir -p "$out/$scenario"
        echo "== $scenario / $algorithm (seed $seed, $budget evaluations) =="
        # Exit status 3: planned and written, but the best trajectory is not feasible.
        plan_status=0
        "$cli" plan --scenario "$root/deploy/scenarios/$scenario.yaml" --algorithm "$algorithm" \
            --seed "$seed" --max-evaluations "$budget" --domain "$domain" --out "$dir" \
            --timeout 600 >"$dir.summary.json" || plan_status=$?
        [ "$plan_status" = 0 ] || [ "$plan_status" = 3 ] || exit "$plan_status"
        cat "$dir.summary.json"
        [ "$plan_status" = 0 ] ||
            echo "demo: $scenario / $algorithm: NOT feasible (reasons in $dir/result.json)"
        "$cli" plot --result "$dir" >/dev/null
    done
    "$cli" plot --comparison "$out/$scenario" >/dev/null
    echo "-- $out/$scenario/comparison.md:"
    cat "$out/$scenario/comparison.md"
done
echo "demo: done in $(( $(date +%s) - start )) s; results, plots and tables under $out"
