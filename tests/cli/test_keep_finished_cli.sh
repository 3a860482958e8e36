#!/usr/bin/env bash
# Retention of finished requests' checkpoint records (issue 17): `coordinator --keep-finished`
# (default 1d) removes a finished record once it is older than that, while running and at start;
# 0 keeps it. And `watch` JSON best lines carry the timed joint samples: the final one equals the
# plan's trajectory.csv (times and q1..q6). DDS domain 208 (no other test uses it).
# Usage: test_keep_finished_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
dds_test=1
coordinator_pid=
export TRAJSWARM_DOMAIN=208
request=(--scenario "$deploy/scenarios/free.yaml" --algorithm pso --max-evaluations 1500)

start_coordinator() {  # LOG ARGS...
    local log="$1"; shift
    "$cli" coordinator --state-dir "$tmp/state" "$@" 2>"$log" &
    coordinator_pid=$!
    pids+=("$coordinator_pid")
    wait_for_process_log "$log" "coordinator serving" "$coordinator_pid" coordinator
}
stop_coordinator() {
    kill -TERM "$coordinator_pid"; wait "$coordinator_pid" || fail "coordinator exited $?"
    forget_pid "$coordinator_pid"
    coordinator_pid=
}
records() { ls "$tmp/state" | grep -v '\.1\.ckpt$' | grep -c '\.ckpt$' || true; }  # requests

rc=0
"$cli" coordinator --state-dir "$tmp/state" --keep-finished 1week >/dev/null 2>&1 || rc=$?
[ "$rc" -eq 2 ] || fail "--keep-finished 1week: exit $rc, expected 2"
help=$("$cli" coordinator --help)
echo "$help" | grep -q -- "--keep-finished TEXT=1d " || fail "--help lacks --keep-finished's default 1d: $help"

"$cli" worker --threads 1 --name keep 2>"$tmp/worker.log" &
pids+=($!); wait_for_process_log "$tmp/worker.log" "evaluation thread" "${pids[-1]}" worker

# While running: a record older than --keep-finished 3s goes; watch gets the joints meanwhile.
start_coordinator "$tmp/c1.log" --keep-finished 3s
"$cli" watch --request keep-1 >"$tmp/watch.out" 2>"$tmp/watch.log" &
watch_pid=$!; pids+=($watch_pid)
wait_for_process_log "$tmp/watch.log" "following a coordinator" "$watch_pid" watch
rc=0
"$cli" plan "${request[@]}" --seed 1 --request-id keep-1 --out "$tmp/run1" >/dev/null 2>"$tmp/plan1.log" || rc=$?
[ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || fail "plan keep-1: exit $rc: $(tail -3 "$tmp/plan1.log")"
[ "$(records)" -ge 1 ] || fail "no record of the finished request"
wait_for_process_log "$tmp/c1.log" "request 'keep-1': finished record removed (--keep-finished 3 s)" "$coordinator_pid" coordinator
[ "$(records)" -eq 0 ] || fail "records left after --keep-finished 3s: $(ls "$tmp/state")"
wait "$watch_pid" || fail "watch exited $?"
"$py" - "$tmp/watch.out" "$tmp/run1/trajectory.csv" <<'PY' || fail "watch best lines: $(head -c 600 "$tmp/watch.out")"
import csv, json, sys
bests = [l for l in map(json.loads, open(sys.argv[1])) if l["type"] == "best"]
assert bests, "no best line"
for b in bests:
    assert len(b["times"]) == b["samples"] > 1, (len(b["times"]), b["samples"])
    assert len(b["joints"]) == len(b["times"]) and all(len(q) == 6 for q in b["joints"])
    assert len(b["positions"]) == len(b["times"]) and all(len(p) == 3 for p in b["positions"])
rows = list(csv.DictReader(open(sys.argv[2])))
final = bests[-1]
assert len(rows) == len(final["times"]), (len(rows), len(final["times"]))
for row, t, q in zip(rows, final["times"], final["joints"]):
    assert abs(float(row["t"]) - t) <= 1e-12, (row["t"], t)
    for j in range(6):
        assert abs(float(row[f"q{j + 1}"]) - q[j]) <= 1e-12, (j, row[f"q{j + 1}"], q[j])
print(f"{len(bests)} best lines; final: {len(rows)} joint samples equal to trajectory.csv")
PY
stop_coordinator

# 0 keeps records; at start, a record older than the default day goes, a fresh one stays.
start_coordinator "$tmp/c2.log" --keep-finished 0
for n in 2 3; do
    rc=0
    "$cli" plan "${request[@]}" --seed $n --request-id keep-$n --out "$tmp/run$n" >/dev/null \
        2>"$tmp/plan$n.log" || rc=$?
    [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || fail "plan keep-$n: exit $rc: $(tail -3 "$tmp/plan$n.log")"
done
sleep 4
grep -q "finished record removed" "$tmp/c2.log" && fail "--keep-finished 0 removed a record"
[ "$(records)" -eq 2 ] || fail "records of keep-2 and keep-3 missing: $(ls "$tmp/state")"
stop_coordinator
# keep-2's record files were written two days ago.
for f in "$tmp"/state/*.ckpt; do
    "$py" -c "import sys; sys.exit(0 if b'keep-2' in open(sys.argv[1], 'rb').read() else 1)" "$f" \
        && touch -d "2 days ago" "$f"
done
start_coordinator "$tmp/c3.log"
grep -q "request 'keep-2': finished record removed" "$tmp/c3.log" || fail "old record kept at start: $(cat "$tmp/c3.log")"
grep -q "request 'keep-3': finished record removed" "$tmp/c3.log" && fail "fresh record removed at start"
remaining=$(cat "$tmp"/state/*.ckpt | grep -ac "keep-3" || true)
[ "$remaining" -ge 1 ] || fail "keep-3's record is gone"
cat "$tmp"/state/*.ckpt | grep -aq "keep-2" && fail "keep-2's record is still there"
echo "keep-finished CLI: all checks passed"
