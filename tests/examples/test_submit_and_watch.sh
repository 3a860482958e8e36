#!/usr/bin/env bash
# The example client (services/examples/01_submit_and_watch.cpp) against a real deployment on its
# own DDS domain (228): a coordinator and two one-thread workers, every process with the
# loopback-only profile.
#
# Asserts:
#  - bad input (missing scenario file, malformed number) exits 2 with a message naming it, before
#    any DDS entity exists;
#  - the binary contains no code of trajswarm's own libraries (only trajswarm_idl and Fast DDS);
#  - a GA run (seed 7, 2000 evaluations) exits 0 with state SUCCEEDED, received at least one
#    progress and one best-trajectory sample (counts equal to the lines it printed), and its best
#    cost, printed with %.17g, is bit for bit the cost.total of result.json from
#    `trajswarm plan --in-process` with the same request; evaluations, iterations and stop
#    reason match too; its last best trajectory carries that cost; the coordinator served the
#    request id the example generated.
# Usage: test_submit_and_watch.sh TRAJSWARM EXAMPLE DEPLOY_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../support/processes.sh"
cli="$1"
example="$2"
deploy="$3"
readonly domain=228
readonly profile="$deploy/dds/loopback.xml"
readonly scenario="$deploy/scenarios/two_obstacles.yaml"
readonly robot=(--urdf "$deploy/robots/kr15/kr15.urdf" --limits "$deploy/robots/kr15/kr15_limits.yaml")
readonly request=(--algorithm ga --seed 7 --max-evaluations 2000)
start_process_test trajswarm_example 25
[ -r "$profile" ] || fail "no loopback profile at $profile"
started=$(now_ms)

# --- bad input: a message and exit 2 (files and numbers are checked before DDS starts) --------
code=0
"$example" --scenario "$tmp/missing.yaml" "${robot[@]}" "${request[@]}" --domain "$domain" \
    --profile "$profile" >"$tmp/missing.out" 2>&1 || code=$?
[ "$code" = 2 ] || fail "missing scenario: exit $code, expected 2"
grep -q "error: --scenario: cannot open '$tmp/missing.yaml'" "$tmp/missing.out" ||
    fail "missing scenario: no message naming the file: $(cat "$tmp/missing.out")"
code=0
"$example" --scenario "$scenario" "${robot[@]}" --seed 7x --domain "$domain" \
    --profile "$profile" >"$tmp/bad_seed.out" 2>&1 || code=$?
[ "$code" = 2 ] || fail "--seed 7x: exit $code, expected 2"
grep -q "error: --seed: '7x' is not a non-negative 64-bit integer" "$tmp/bad_seed.out" ||
    fail "--seed 7x: unexpected message: $(cat "$tmp/bad_seed.out")"
echo "bad input: missing scenario and malformed seed rejected with exit 2"

# --- the transport rule: a profile with Fast DDS's builtin transports is refused (exit 2) -----
# Run in a new network namespace that has no interface up: even if the check regressed, no
# packet could leave (and domain 229 has no other participant to reach over shared memory).
sed 's#<useBuiltinTransports>false</useBuiltinTransports>#<useBuiltinTransports>true</useBuiltinTransports>#' \
    "$profile" >"$tmp/builtin.xml"
grep -q '<useBuiltinTransports>true' "$tmp/builtin.xml" || fail "could not derive builtin.xml"
if unshare --net true 2>/dev/null; then
    code=0
    unshare --net "$example" --scenario "$scenario" "${robot[@]}" --domain 229 \
        --profile "$tmp/builtin.xml" --timeout 3 >"$tmp/builtin.out" 2>&1 || code=$?
    [ "$code" = 2 ] || fail "builtin-transport profile: exit $code, expected 2"
    grep -q "enables Fast DDS's builtin transports" "$tmp/builtin.out" ||
        fail "builtin-transport profile: unexpected message: $(cat "$tmp/builtin.out")"
    echo "transport rule: a profile with useBuiltinTransports true is refused with exit 2"
else
    echo "note: 'unshare --net' is not available here; the builtin-transport refusal is not run"
fi

# --- only the generated types and Fast DDS: no symbol of trajswarm's own namespaces -----------
command -v nm >/dev/null || fail "nm (binutils) is not installed"
nm -C "$example" >"$tmp/symbols.txt" || fail "nm could not read $example"
# The positive control: the generated types are there, so the symbol table is readable.
grep -q ' trajswarm_idl::PlanRequest::' "$tmp/symbols.txt" || fail "no trajswarm_idl symbols seen"
if grep -E ' trajswarm::' "$tmp/symbols.txt" >"$tmp/ours.txt"; then
    fail "the example contains trajswarm library code: $(head -3 "$tmp/ours.txt")"
fi

# --- the reference: the same request in process (bit-identical by design) -------------------
"$cli" plan --in-process --scenario "$scenario" "${request[@]}" --threads 1 --out "$tmp/ref" \
    >"$tmp/ref.out" 2>"$tmp/ref.log" || fail "in-process plan exited $?"

# --- the deployment ----------------------------------------------------------------------------
"$cli" coordinator --domain "$domain" --profile "$profile" --state-dir "$tmp/state" \
    >"$tmp/coordinator.log" 2>&1 &
pids+=($!)
for n in 1 2; do
    "$cli" worker --threads 1 --name "example-worker-$n" --domain "$domain" --profile "$profile" \
        >"$tmp/worker$n.log" 2>&1 &
    pids+=($!)
done
wait_for_count "$tmp/coordinator.log" "worker 'example-worker-[12]' joined" 2 \
    "the coordinator did not see both workers within 30 s"

# In the background so that INT/TERM reach the trap at once; bounded by its own --timeout.
client_started=$(now_ms)
"$example" --scenario "$scenario" "${robot[@]}" "${request[@]}" --timeout 60 --domain "$domain" \
    --profile "$profile" >"$tmp/example.out" 2>"$tmp/example.log" &
pids+=($!)
code=0
wait "${pids[-1]}" || code=$?
[ "$code" = 0 ] || fail "the example exited $code"
echo "example: exit 0 after $(seconds_since "$client_started") s"

request_id=$(sed -n "s/^submitted request '\([^']*\)'.*/\1/p" "$tmp/example.out")
[ -n "$request_id" ] || fail "the example printed no request id"
grep -q "request '$request_id' SUCCEEDED" "$tmp/coordinator.log" ||
    fail "the coordinator log does not show request '$request_id' SUCCEEDED"

"$py" - "$tmp/example.out" "$tmp/ref/result.json" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
ref = json.load(open(sys.argv[2]))
def field(name):
    values = [l[len(name) + 2:] for l in lines if l.startswith(name + ": ")]
    assert len(values) == 1, f"expected one '{name}:' line, got {values}"
    return values[0]
assert field("state") == "SUCCEEDED", field("state")
assert field("reason") == ref["stop_reason"], (field("reason"), ref["stop_reason"])
total = ref["cost"]["total"]
printed = field("best cost")
# Bit for bit: %.17g round-trips a double, and both sides print the same digits.
assert float(printed) == total and printed == "%.17g" % total, (printed, repr(total))
assert int(field("evaluations")) == ref["evaluations"], (field("evaluations"), ref["evaluations"])
assert int(field("iterations")) == ref["iterations"], (field("iterations"), ref["iterations"])
progress = [l for l in lines if l.startswith("progress: ")]
bests = [l for l in lines if l.startswith("best: ")]
assert len(progress) >= 1 and int(field("progress samples received")) == len(progress)
assert len(bests) >= 1 and int(field("best-trajectory samples received")) == len(bests)
last_cost = bests[-1].split("cost ")[1].split(",")[0]
assert last_cost == printed, (bests[-1], printed)
print(f"example: SUCCEEDED, best cost {printed} == in-process cost.total, "
      f"{field('evaluations')} evaluations, {len(progress)} progress and {len(bests)} best samples")
PY
echo "total $(seconds_since "$started") s (before cleanup)"
