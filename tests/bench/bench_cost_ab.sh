#!/usr/bin/env bash
# A/B of the cost evaluation: two bench_cost binaries alternated ROUNDS times in one run; prints
# the median CPU time per evaluation of each and their ratio (docs/benchmarks.md).
# Usage: tests/bench/bench_cost_ab.sh BEFORE/bench_cost AFTER/bench_cost [ROUNDS]
# FILTER (default BM_Evaluate) and MIN_TIME (default 0.5 s) in the environment select the
# benchmarks, e.g. FILTER='BM_Phase' for the phases; a benchmark only one binary has is listed
# with a dash for the other.
set -euo pipefail
before="$1"; after="$2"; rounds="${3:-5}"
out=$(mktemp); trap 'rm -f "$out"' EXIT
for round in $(seq "$rounds"); do
    for which in before after; do
        bin=$before; [ "$which" = after ] && bin=$after
        "$bin" --benchmark_filter="${FILTER:-BM_Evaluate}" --benchmark_min_time="${MIN_TIME:-0.5}" \
            --benchmark_format=csv \
            2>/dev/null | grep '^"BM' | sed "s/^/$which,/" >>"$out"
    done
done
/usr/bin/python3 - "$out" <<'PY'
import csv, collections, statistics, sys
times = collections.defaultdict(list)
for row in csv.reader(open(sys.argv[1])):
    times[(row[1], row[0])].append(float(row[4]))  # cpu_time, ns
print("| benchmark | before (us) | after (us) | after / before |")
print("|---|---|---|---|")
for name in sorted({k[0] for k in times}):
    b = statistics.median(times[(name, "before")]) if times[(name, "before")] else None
    a = statistics.median(times[(name, "after")]) if times[(name, "after")] else None
    cell = lambda v: "-" if v is None else "%.1f" % (v / 1e3)
    ratio = "-" if a is None or b is None else "%.3f" % (a / b)
    print("| %s | %s | %s | %s |" % (name, cell(b), cell(a), ratio))
PY
