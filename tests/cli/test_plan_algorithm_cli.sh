#!/usr/bin/env bash
# `trajswarm plan`: which engine runs. --help lists every engine of the registry; without
# --algorithm the scenario's `algorithm:` key decides (also over DDS, where the client fills the
# request's algorithm); --algorithm overrides it; a name that is no engine, or no name at all, is
# refused (exit 2) with the engines listed. About 2 s.
# Usage: test_plan_algorithm_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
engines="ga, pso, sa, cmaes"  # the registry's order (algorithm_registry.cpp)

"$cli" plan --help >"$tmp/help" || fail "plan --help exited $?"
grep -q -- "--algorithm" "$tmp/help" || fail "--help does not show --algorithm"
tr -s ' \n' ' ' <"$tmp/help" | grep -qF "one of: $engines" \
    || fail "--help does not list the engines '$engines': $(cat "$tmp/help")"

# A copy of free.yaml beside the robot files it names (relative paths), with an `algorithm:` key.
mkdir -p "$tmp/scenarios"
ln -s "$deploy/robots" "$tmp/robots"
with_key() {  # NAME VALUE: a scenario named NAME whose algorithm is VALUE
    sed "s|^name: free$|name: free\nalgorithm: $2|" "$deploy/scenarios/free.yaml" \
        >"$tmp/scenarios/$1.yaml"
    grep -q "^algorithm: $2$" "$tmp/scenarios/$1.yaml" || fail "could not add the key to $1"
}
with_key sa_default sa
with_key typo tabu
free="$deploy/scenarios/free.yaml"

algorithm_of() {  # OUT_DIR: the algorithm result.json records
    "$py" -c 'import json,sys; print(json.load(open(sys.argv[1] + "/result.json"))["algorithm"])' "$1"
}
small=(--in-process --seed 1 --threads 1 --max-evaluations 100)
"$cli" plan "${small[@]}" --scenario "$tmp/scenarios/sa_default.yaml" --out "$tmp/a" \
    >/dev/null 2>"$tmp/err" || fail "plan with the scenario's algorithm exited $?: $(cat "$tmp/err")"
[ "$(algorithm_of "$tmp/a")" = sa ] || fail "the scenario's algorithm sa was not used"
"$cli" plan "${small[@]}" --scenario "$tmp/scenarios/sa_default.yaml" --algorithm pso \
    --out "$tmp/b" >/dev/null 2>"$tmp/err" || fail "plan with --algorithm exited $?"
[ "$(algorithm_of "$tmp/b")" = pso ] || fail "--algorithm pso did not override the scenario's sa"

expect_usage_error() {  # EXPECTED_TEXT ARGS...: exit 2, the text on stderr, nothing on stdout
    local expected="$1"
    shift
    set +e
    out=$(timeout 20 "$cli" "$@" 2>"$tmp/err"); rc=$?
    set -e
    [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2"
    grep -qF -- "$expected" "$tmp/err" || fail "'$*': no '$expected' in: $(cat "$tmp/err")"
    [ -z "$out" ] || fail "'$*' printed on stdout: $out"
}
expect_usage_error "(known: $engines)" plan "${small[@]}" --scenario "$free" --out "$tmp/c"
expect_usage_error "add \`algorithm: NAME\` to the scenario" \
    plan "${small[@]}" --scenario "$free" --out "$tmp/c"
expect_usage_error "unknown algorithm 'tabu' (known: $engines)" \
    plan "${small[@]}" --scenario "$free" --algorithm tabu --out "$tmp/c"
expect_usage_error "the scenario's algorithm 'tabu' is not an engine (known: $engines)" \
    plan "${small[@]}" --scenario "$tmp/scenarios/typo.yaml" --out "$tmp/c"
expect_usage_error "the scenario's algorithm 'tabu' is not an engine" \
    plan "${small[@]}" --scenario "$tmp/scenarios/typo.yaml" --algorithm ga --out "$tmp/c"
[ ! -e "$tmp/c" ] || fail "a refused plan created its output directory"

# Over DDS the client resolves the name before sending: with no coordinator on the domain (170: no
# other test uses it) the request is logged with the scenario's engine, then given up (exit 5).
set +e
"$cli" plan --scenario "$tmp/scenarios/sa_default.yaml" --seed 1 --out "$tmp/dds" --domain 170 \
    --coordinator-wait 1 >/dev/null 2>"$tmp/err"; rc=$?
set -e
[ "$rc" -eq 5 ] || fail "DDS plan without a coordinator exited $rc, expected 5: $(cat "$tmp/err")"
grep -q "plan: scenario 'free', sa seed 1" "$tmp/err" \
    || fail "the DDS request was not made with the scenario's sa: $(cat "$tmp/err")"
expect_usage_error "add \`algorithm: NAME\` to the scenario" \
    plan --scenario "$free" --seed 1 --out "$tmp/dds2" --domain 170 --coordinator-wait 1
echo "OK"
