#!/usr/bin/env bash
# The examples of the core API (services/examples/02_*, 03_*) against the CLI, no DDS.
# Asserts:
#  - example 02's cost of the initial guess is bit for bit `trajswarm evaluate --initial`'s
#    cost.total, and its moved candidate has a different cost;
#  - example 03 (PSO, seed 1, 2,000 evaluations) reaches bit for bit the best cost of
#    `trajswarm plan --in-process` with the same algorithm, seed and budget, with as many
#    evaluations;
#  - both exit 2 with a message on a scenario file that does not exist.
# Usage: test_core_examples.sh TRAJSWARM EXAMPLE_02 EXAMPLE_03 DEPLOY_DIR
set -euo pipefail
cli="$1"
example_evaluate="$2"
example_ask_tell="$3"
deploy="$4"
readonly scenario="$deploy/scenarios/two_obstacles.yaml"
py=/usr/bin/python3
tmp="$(mktemp -d /tmp/trajswarm_core_examples.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT

fail() {
    echo "FAIL: $*" >&2
    exit 1
}

"$example_evaluate" "$scenario" > "$tmp/02.out"
cat "$tmp/02.out"
"$cli" evaluate --scenario "$scenario" --initial > "$tmp/evaluate.json"
guess=$(sed -n 's/^initial guess: total \([^,]*\),.*/\1/p' "$tmp/02.out")
moved=$(sed -n 's/^moved candidate: total \([^,]*\),.*/\1/p' "$tmp/02.out")
expected=$("$py" -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["cost"]["total"]))' \
    "$tmp/evaluate.json")
"$py" - "$guess" "$moved" "$expected" <<'PY' || fail "example 02 disagrees with trajswarm evaluate"
import sys
guess, moved, expected = (float(v) for v in sys.argv[1:])
print(f"example 02: {guess!r}, trajswarm evaluate: {expected!r}, moved: {moved!r}")
sys.exit(0 if guess == expected and moved != guess else 1)
PY

"$example_ask_tell" "$scenario" pso 2000 > "$tmp/03.out"
tail -n 3 "$tmp/03.out"
"$cli" plan --in-process --scenario "$scenario" --algorithm pso --seed 1 --max-evaluations 2000 \
    --threads 1 --out "$tmp/plan" > "$tmp/plan.out" 2> "$tmp/plan.err" ||
    [ $? = 3 ] || fail "trajswarm plan failed: $(tail -n 5 "$tmp/plan.err")"
"$py" - "$tmp/03.out" "$tmp/plan/result.json" <<'PY' || fail "example 03 disagrees with trajswarm plan"
import json, re, sys
last = open(sys.argv[1]).read().strip().splitlines()[-1]
match = re.match(r"pso, seed 1: best cost (\S+) after (\d+) evaluations", last)
assert match, last
result = json.load(open(sys.argv[2]))
best, evaluations = float(match.group(1)), int(match.group(2))
print(f"example 03: {best!r} after {evaluations}; plan: {result['cost']['total']!r} after "
      f"{result['evaluations']}")
sys.exit(0 if best == result["cost"]["total"] and evaluations == result["evaluations"] else 1)
PY

for example in "$example_evaluate" "$example_ask_tell"; do
    status=0
    "$example" "$tmp/no_such.yaml" > /dev/null 2> "$tmp/err" || status=$?
    [ "$status" = 2 ] || fail "$(basename "$example") on a missing file: exit $status, expected 2"
    grep -q "no_such.yaml" "$tmp/err" || fail "$(basename "$example"): message does not name the file"
done
echo "PASS"
