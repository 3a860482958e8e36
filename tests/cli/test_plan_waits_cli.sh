#!/usr/bin/env bash
# Finite, talkative waits (issue 17): a distributed `plan` with no coordinator on its domain gives
# up after --coordinator-wait with a clear message and exit 5, logging every 5 s while it waits;
# with a coordinator but no worker it cancels after --worker-wait (exit 5, nothing evaluated,
# nothing written). The defaults are in --help. DDS domains 214 and 215 (no other test uses
# them).
# Usage: test_plan_waits_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
dds_test=1
request=(--scenario "$deploy/scenarios/free.yaml" --algorithm ga --seed 1 --max-evaluations 2000)

help=$("$cli" plan --help)
echo "$help" | grep -q -- "--coordinator-wait FLOAT=30 " || fail "plan --help does not give --coordinator-wait's default 30: $help"
echo "$help" | grep -q -- "--worker-wait FLOAT=60 " || fail "plan --help does not give --worker-wait's default 60: $help"

# No coordinator on domain 214.
rc=0
start=$(date +%s)
"$cli" plan "${request[@]}" --domain 214 --coordinator-wait 7 --out "$tmp/none" >"$tmp/none.out" \
    2>"$tmp/none.log" || rc=$?
elapsed=$(( $(date +%s) - start ))
[ "$rc" -eq 5 ] || fail "no coordinator: exit $rc, expected 5: $(cat "$tmp/none.log")"
[ "$elapsed" -lt 25 ] || fail "no coordinator: gave up after $elapsed s, expected about 7"
grep -q "no coordinator has answered on domain 214 for 5 s (giving up after 7 s: --coordinator-wait)" "$tmp/none.log" \
    || fail "no 'still waiting' line: $(cat "$tmp/none.log")"
grep -q "no coordinator answered on domain 214 within the --coordinator-wait (is a coordinator running on this domain?)" "$tmp/none.log" \
    || fail "no clear final message: $(cat "$tmp/none.log")"
[ ! -e "$tmp/none/result.json" ] || fail "a result was written without a coordinator"
[ -z "$(cat "$tmp/none.out")" ] || fail "stdout not empty: $(cat "$tmp/none.out")"
# --timeout first: the same status.
rc=0
"$cli" plan "${request[@]}" --domain 214 --timeout 1 --out "$tmp/none" >/dev/null 2>"$tmp/t.log" || rc=$?
[ "$rc" -eq 5 ] || fail "no coordinator, --timeout 1: exit $rc, expected 5: $(cat "$tmp/t.log")"

# A coordinator on domain 215, no worker.
"$cli" coordinator --domain 215 --state-dir "$tmp/state" 2>"$tmp/coordinator.log" &
pids+=($!)
for _ in $(seq 300); do grep -q "coordinator serving" "$tmp/coordinator.log" && break; sleep 0.1; done
grep -q "coordinator serving" "$tmp/coordinator.log" || fail "coordinator: $(cat "$tmp/coordinator.log")"
rc=0
"$cli" plan "${request[@]}" --domain 215 --worker-wait 7 --out "$tmp/idle" >"$tmp/idle.out" \
    2>"$tmp/idle.log" || rc=$?
[ "$rc" -eq 5 ] || fail "no worker: exit $rc, expected 5: $(cat "$tmp/idle.log")"
grep -q "has waited 5 s for a worker (giving up after 7 s: --worker-wait)" "$tmp/idle.log" \
    || fail "no 'still waiting for a worker' line: $(cat "$tmp/idle.log")"
grep -q "no worker joined within --worker-wait (is a worker running on domain 215?)" "$tmp/idle.log" \
    || fail "no clear final message: $(cat "$tmp/idle.log")"
grep -q "cancelling request" "$tmp/idle.log" || fail "the request was not cancelled: $(cat "$tmp/idle.log")"
[ ! -e "$tmp/idle/result.json" ] || fail "a result was written without a worker"

# A worker on domain 215, and a long plan whose coordinator falls silent (SIGSTOP): after the
# --coordinator-wait the client gives up with status 1, saying so every 5 s while it waits.
"$cli" worker --domain 215 --threads 1 2>"$tmp/worker.log" &
pids+=($!)
coordinator_pid=${pids[0]}
"$cli" plan --scenario "$deploy/scenarios/free.yaml" --algorithm ga --seed 1 \
    --max-evaluations 5000000 --domain 215 --coordinator-wait 7 --out "$tmp/silent" \
    >"$tmp/silent.out" 2>"$tmp/silent.log" &
plan_pid=$!
pids+=($plan_pid)
for _ in $(seq 300); do grep -q "RUNNING" "$tmp/silent.log" && break; sleep 0.1; done
grep -q "RUNNING" "$tmp/silent.log" || fail "the long plan never ran: $(cat "$tmp/silent.log")"
kill -STOP "$coordinator_pid"
rc=0
wait "$plan_pid" || rc=$?
kill -CONT "$coordinator_pid"
[ "$rc" -eq 1 ] || fail "silent coordinator: exit $rc, expected 1: $(cat "$tmp/silent.log")"
grep -q "the coordinator has been silent for 5 s (giving up after the --coordinator-wait)" "$tmp/silent.log" \
    || fail "no 'silent coordinator' line: $(cat "$tmp/silent.log")"
grep -q "the coordinator has been silent for [0-9]* s (--coordinator-wait); nothing written" "$tmp/silent.log" \
    || fail "no clear final message: $(cat "$tmp/silent.log")"

# Bad values are usage errors.
for bad in "--coordinator-wait -1" "--worker-wait inf"; do
    rc=0
    "$cli" plan "${request[@]}" --domain 214 $bad >/dev/null 2>&1 || rc=$?
    [ "$rc" -eq 2 ] || fail "$bad: exit $rc, expected 2"
done
echo "plan waits CLI: all checks passed"
