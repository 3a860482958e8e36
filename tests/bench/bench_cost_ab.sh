#!/usr/bin/env bash
# A/B of the cost evaluation: two bench_cost binaries alternated ROUNDS times in one run; prints
# the median CPU time per evaluation of each and their ratio (docs/benchmarks.md).
# Usage: tests/bench/bench_cost_ab.sh BEFORE/bench_cost AFTER/bench_cost [ROUNDS]
set -euo pipefail
before="$1"; after="$2"; rounds="${3:-5}"
out=$(mktemp); trap 'rm -f "$out"' EXIT
for round in $(seq "$rounds"); do
    for which in before after; do
        bin=$before; [ "$which" = after ] && bin=$after
        "$bin" --benchmark_filter='BM_Evaluate' --benchmark_min_time=0.5 --benchmark_format=csv \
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
    b, a = statistics.median(times[(name, "before")]), statistics.median(times[(name, "after")])
    print("| %s | %.1f | %.1f | %.3f |" % (name, b / 1e3, a / 1e3, a / b))
PY
