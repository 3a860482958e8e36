#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (-DTRAJSWARM_FUZZ=ON, AddressSanitizer) in their own
# build directory and runs each, one after the other, for RUNS inputs starting from the
# committed corpus (docs/testing.md, "Fuzzing"). New interesting inputs go to a scratch corpus
# (not the committed one); a crash leaves crash-* in OUT_DIR/<target>/ and fails the script.
#
#   tests/fuzz/run_fuzzers.sh [--runs N] [--targets "scenario urdf checkpoint wire"]
#                             [--build-dir DIR] [--out DIR] [--jobs N]
# Defaults: 1000000 inputs per target, build-fuzz/ in the source tree, out under the build dir,
# -j2 for the build. Needs clang and libFuzzer (deploy/packages.txt).
set -euo pipefail
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
runs=1000000
targets="scenario urdf checkpoint wire"
build="$source_dir/build-fuzz"
out=""
jobs=2
while [ $# -gt 0 ]; do
    case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --targets) targets="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h | --help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run_fuzzers.sh: unknown option $1" >&2; exit 64 ;;
    esac
done
[[ "$runs" =~ ^[0-9]+$ ]] || { echo "run_fuzzers.sh: --runs needs a number" >&2; exit 64; }
out="${out:-$build/fuzz_runs}"
command -v clang++ >/dev/null || { echo "run_fuzzers.sh: clang++ is not installed" >&2; exit 1; }

mkdir -p "$build"
cmake -S "$source_dir" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
    -DTRAJSWARM_FUZZ=ON -DTRAJSWARM_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
    { cat "$build/configure.log" >&2; exit 1; }
fuzzers=()
for target in $targets; do fuzzers+=("fuzz_$target"); done
cmake --build "$build" -j"$jobs" --target "${fuzzers[@]}"

# Fast DDS itself trips ASan's new-delete-type-mismatch check (not our code).
export ASAN_OPTIONS="new_delete_type_mismatch=0:detect_leaks=0:${ASAN_OPTIONS:-}"
status=0
for target in $targets; do
    work="$out/$target"
    mkdir -p "$work/corpus"
    echo "== fuzz_$target: $runs inputs (corpus tests/fuzz/corpus/$target, new inputs in $work/corpus)"
    start=$(date +%s)
    # -rss_limit_mb: a 1 MiB document may legitimately take some memory; -timeout: one input
    # taking more than 10 s is a finding (a parser that can be driven to block the service).
    if ! (cd "$work" && "$build/tests/fuzz/fuzz_$target" -runs="$runs" -max_len=65536 \
        -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        "$work/corpus" "$source_dir/tests/fuzz/corpus/$target" >"$work/fuzz.log" 2>&1); then
        status=1
        echo "   FAILED: see $work/fuzz.log and $work/crash-* / timeout-* / oom-*"
        grep -m3 -E "ERROR|SUMMARY|Test unit written" "$work/fuzz.log" || true
    fi
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$work/fuzz.log" | tr '\n' ' '
    echo "($(($(date +%s) - start)) s)"
done
exit "$status"
