#!/usr/bin/env bash
# One attack of issue 15 (tests/hostile/hostile.cpp) against a coordinator and two one-thread
# workers on their own DDS domain, loopback profile only. After the attack (or during it, for
# attacks on a running plan):
#  - no process died;
#  - a new client is served: `trajswarm plan` (GA, seed 7, 2000 evaluations, two_obstacles;
#    20,000 for the attacks on a running plan)
#    exits 0 and its result.json (timings, thread counts and request id aside), history.csv and
#    trajectory.csv are identical to `trajswarm plan --in-process` with the same arguments;
#  - the coordinator's peak resident memory (VmHWM) stays under the attack's stated bound;
#  - what the attack itself must show (below, per attack).
# Usage: test_hostile.sh ATTACK DOMAIN TRAJSWARM HOSTILE DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/case_test.sh" "$@"
attack="$case_name"
hostile="$program"
readonly profile="$deploy/dds/loopback.xml"
readonly scenario="$deploy/scenarios/two_obstacles.yaml"
readonly urdf="$deploy/robots/kr15/kr15.urdf"
# Attacks on a running plan need it to run long enough for the attacker to see and answer it.
case "$attack" in
forged_status | problem_revision | spoofed_heartbeats | forged_batches | duplicate_id | forged_cancel)
    evaluations=20000
    ;;
*) evaluations=2000 ;;
esac
readonly request=(--scenario "$scenario" --algorithm ga --seed 7 --max-evaluations "$evaluations")
start_process_test trajswarm_hostile 30 "$domain"

alive() {
    local name pid
    for name in coordinator worker1 worker2; do
        pid="${proc[$name]}"
        kill -0 "$pid" 2>/dev/null || fail "$name (pid $pid) died during the attack"
    done
}
peak_mb() { awk '/VmHWM/ { printf "%d", $2 / 1024 }' "/proc/$1/status"; }
hostile_run() {
    "$hostile" "$@" --domain "$domain" --profile "$profile" >"$tmp/hostile.out" 2>"$tmp/hostile.log" ||
        fail "hostile program exited $?"
    cat "$tmp/hostile.out"
}
# A client plan on the domain, compared with the in-process reference.
plan_and_compare() {
    local out="$tmp/$1"
    "$cli" plan "${request[@]}" --domain "$domain" --profile "$profile" --timeout 90 \
        --out "$out" >"$tmp/$1.out" 2>"$tmp/$1.log" || fail "client '$1' exited $?"
    expect_same_result "$tmp/ref" "$out" "client '$1'"
}
# attack_during_victim_plan ATTACK ARGS...: the hostile program in the background (ARGS, then the
# domain and profile) until it logs "ready", a victim's plan compared with the reference, then
# the attack stopped.
attack_during_victim_plan() {
    "$hostile" "$@" --domain "$domain" --profile "$profile" >"$tmp/hostile.out" \
        2>"$tmp/hostile.log" &
    local hpid=$!
    pids+=($hpid)
    wait_for_log "$tmp/hostile.log" "ready" 20
    plan_and_compare victim
    kill -TERM "$hpid" 2>/dev/null || true
    wait "$hpid" 2>/dev/null || true
}

"$cli" plan --in-process "${request[@]}" --threads 1 --out "$tmp/ref" >"$tmp/ref.out" \
    2>"$tmp/ref.log" || fail "in-process reference exited $?"

declare -A proc
"$cli" coordinator --domain "$domain" --profile "$profile" --state-dir "$tmp/state" \
    --client-grace-seconds 2 >"$tmp/coordinator.out" 2>"$tmp/coordinator.log" &
proc[coordinator]=$!
pids+=($!)
for w in 1 2; do
    "$cli" worker --domain "$domain" --profile "$profile" --threads 1 --name "worker$w" \
        >"$tmp/worker$w.out" 2>"$tmp/worker$w.log" &
    proc[worker$w]=$!
    pids+=($!)
done
wait_for_log "$tmp/coordinator.log" "coordinator serving" 20
wait_for_log "$tmp/coordinator.log" "worker 'worker1' joined" 20
wait_for_log "$tmp/coordinator.log" "worker 'worker2' joined" 20
coordinator="${proc[coordinator]}"

case "$attack" in
long_keys)
    # 256-character keys on five keyed topics for 4 s: every receiving process drops them.
    bound_mb=200
    hostile_run long-keys --seconds 4 --scenario "$scenario" --urdf "$urdf"
    alive
    grep -q "dropped a received" "$tmp/coordinator.log" ||
        fail "the coordinator logged no dropped sample: did the attack reach it?"
    ;;
deep_urdf)
    # A URDF nested 100,000 deep (700 KB) is refused by the pre-parse check, within 2 s.
    bound_mb=200
    hostile_run deep-urdf --depth 100000 --seconds 10 --scenario "$scenario"
    alive
    grep -q "answered: 2 robot URDF: XML elements nested more than 64 deep" "$tmp/hostile.out" ||
        fail "the deep URDF was not rejected for its depth"
    "$py" -c "import re,sys; t=float(re.search(r'\(([0-9.]+) s\)', open(sys.argv[1]).read()).group(1)); sys.exit(0 if t < 2.0 else 1)" \
        "$tmp/hostile.out" || fail "the rejection took 2 s or more"
    ;;
flood)
    # 10,000 requests over the coordinator's life (each rejected at once, and unregistered by its
    # sender once answered), ten times the 1,024 instances of any keyed writer or reader: the
    # coordinator answers every one, a watch sees every answer (a finished request is retired
    # only once its readers acknowledged its final status, so a watch that lags loses none), and
    # the next client is served (below) with the coordinator's memory bounded.
    bound_mb=250
    "$cli" watch --domain "$domain" --profile "$profile" >"$tmp/watch.out" 2>"$tmp/watch.log" &
    wpid=$!
    pids+=($wpid)
    wait_for_log "$tmp/watch.log" "following a coordinator" 20
    hostile_run flood --count 10000 --seconds 150
    grep -q "^flood: 10000 requests written" "$tmp/hostile.out" || fail "the flood was not written"
    rejected=0
    seen=0
    for _ in $(seq 600); do
        rejected=$(grep -c "request 'flood-[0-9]*-[0-9]*' of client 'hostile' rejected" "$tmp/coordinator.log" || true)
        seen=$(grep -c '"request_id":"flood-[0-9]*-[0-9]*","state":"REJECTED"' "$tmp/watch.out" || true)
        [ "$rejected" -ge 10000 ] && [ "$seen" -ge 10000 ] && break
        sleep 0.1
    done
    echo "flood: the coordinator answered $rejected of 10000 requests; a watch saw $seen answers; $(grep -m1 "answers seen by the sender" "$tmp/hostile.out")"
    [ "$rejected" -ge 10000 ] || fail "the coordinator answered only $rejected of 10000 flooded requests"
    [ "$seen" -ge 10000 ] || fail "a watch saw only $seen of the 10000 answers"
    grep -q "^flood: 10000 answers seen by the sender" "$tmp/hostile.out" ||
        fail "the sender did not see every answer: $(grep "answers seen" "$tmp/hostile.out")"
    if grep -q "status not published" "$tmp/coordinator.log"; then
        fail "a status could not be published: $(grep -m1 "status not published" "$tmp/coordinator.log")"
    fi
    alive
    ;;
forged_evaluations)
    # A participant answers every batch under the assigned worker's name with cost -1e9 while a
    # victim plans: the victim's result is still the in-process one.
    bound_mb=200
    "$hostile" forged-evaluations --seconds 40 --domain "$domain" --profile "$profile" \
        >"$tmp/hostile.out" 2>"$tmp/hostile.log" &
    hpid=$!
    pids+=($hpid)
    sleep 2
    plan_and_compare victim
    kill -TERM "$hpid" 2>/dev/null || true
    wait "$hpid" 2>/dev/null || true
    alive
    grep -q "answer from a participant that is not" "$tmp/coordinator.log" ||
        fail "the coordinator never saw a forged answer: did the attack reach it?"
    ;;
fake_worker)
    # A third worker, of the attacker's, answers its own batches with cost -1e9 while a victim
    # plans: every forged claim would be the best, so the coordinator re-evaluates each and
    # keeps the real cost; the victim's result is the in-process one.
    bound_mb=200
    attack_during_victim_plan fake-worker --seconds 40
    alive
    grep -q "worker 'fake-worker' joined" "$tmp/coordinator.log" ||
        fail "the coordinator never registered the fake worker"
    answered="$(grep -o "answered by .*" "$tmp/coordinator.log" | tail -1 || true)"
    [[ "$answered" =~ fake-worker=[1-9] ]] ||
        fail "the fake worker answered no batch of the victim's request: $answered"
    corrected="$(grep -c "using the coordinator's" "$tmp/coordinator.log" || true)"
    [ "$corrected" -gt 0 ] || fail "no forged claim was corrected"
    echo "fake_worker: $answered; $corrected forged claims replaced by the real cost"
    ;;
forged_status|problem_revision)
    # While a victim plans: forged SUCCEEDED statuses for its request (it must take only the
    # coordinator's), or its Problem re-published with a higher revision (workers must keep the
    # coordinator's). Either way its result is the in-process one. A `trajswarm watch` of every
    # request shows only the coordinator's statuses: one SUCCEEDED for the victim's request.
    bound_mb=200
    name="${attack/_/-}"
    "$cli" watch --domain "$domain" --profile "$profile" >"$tmp/watch.out" 2>"$tmp/watch.log" &
    wpid=$!
    pids+=($wpid)
    wait_for_log "$tmp/watch.log" "following a coordinator" 20
    attack_during_victim_plan "$name" --seconds 60
    alive
    if [ "$attack" = forged_status ]; then
        grep -q "ignored a status for our request from" "$tmp/victim.log" ||
            fail "the victim saw no forged status: did the attack reach it?"
        victim_id="$(sed -n 's/^request id: \([^ ]*\).*/\1/p' "$tmp/victim.log" | head -1)"
        sleep 1
        succeeded=$(grep -c "\"request_id\":\"$victim_id\",\"state\":\"SUCCEEDED\"" "$tmp/watch.out" || true)
        [ "$succeeded" = 1 ] ||
            fail "watch showed $succeeded SUCCEEDED statuses for '$victim_id' (forged ones believed?)"
        grep -q "watch: ignored" "$tmp/watch.log" || fail "the watch saw no forged status"
    else
        grep -q "ignored a Problem for" "$tmp/worker1.log" "$tmp/worker2.log" ||
            fail "no worker saw a forged Problem: did the attack reach it?"
    fi
    ;;
spoofed_heartbeats | forged_batches | duplicate_id | forged_cancel)
    # While a victim plans, another participant:
    #  - spoofed_heartbeats: says every worker is stopping (the coordinator must keep them);
    #  - forged_batches: hands the workers made-up candidates for the victim's Problem (they
    #    must take work only from the Problem's publisher);
    #  - duplicate_id: submits another request under the victim's request and client ids;
    #  - forged_cancel: cancels the victim's request under its client id, with a guessed token.
    # Either way the victim's result is the in-process one, and the log says what was ignored.
    bound_mb=200
    name="${attack//_/-}"
    attack_during_victim_plan "$name" --seconds 60 --scenario "$scenario"
    alive
    case "$attack" in
    spoofed_heartbeats)
        grep -q "ignored a heartbeat from a participant that is not the worker" \
            "$tmp/coordinator.log" || fail "the coordinator saw no spoofed heartbeat"
        if grep -q "worker 'worker[12]' lost" "$tmp/coordinator.log"; then
            fail "a spoofed heartbeat took a worker out: $(grep -m1 "lost" "$tmp/coordinator.log")"
        fi
        ;;
    forged_batches)
        grep -q "ignored a batch for '.*' from" "$tmp/worker1.log" "$tmp/worker2.log" ||
            fail "no worker saw a forged batch: did the attack reach them?"
        ;;
    duplicate_id)
        grep -q "ignored a request reusing another participant's request id" \
            "$tmp/coordinator.log" || fail "the coordinator saw no duplicate id"
        ;;
    forged_cancel)
        grep -q "ignored a cancel from a participant that is not the submitter" \
            "$tmp/coordinator.log" || fail "the coordinator saw no forged cancel"
        ;;
    esac
    ;;
second_coordinator)
    # A second coordinator on the domain (its own state directory) refuses to start, saying
    # which coordinator it saw; the first goes on serving.
    bound_mb=200
    code=0
    timeout 30 "$cli" coordinator --domain "$domain" --profile "$profile" \
        --state-dir "$tmp/state2" >"$tmp/second.out" 2>"$tmp/second.log" || code=$?
    [ "$code" = 1 ] || fail "the second coordinator exited $code, expected 1 (refusing to start)"
    grep -q "another coordinator (participant .*) is serving DDS domain $domain; refusing to start" \
        "$tmp/second.log" || fail "the second coordinator did not say why it refused"
    alive
    ;;
vanished_client)
    # A client killed (SIGKILL) while its long request runs: once its participant's lease has
    # expired (10 s with the loopback profile) and the coordinator's grace (2 s here) has passed,
    # the request is cancelled and its work stops; the next client is served.
    bound_mb=200
    "$cli" plan --scenario "$scenario" --algorithm ga --seed 7 --max-evaluations 10000000 \
        --domain "$domain" --profile "$profile" --request-id vanishing --out "$tmp/vanishing" \
        >"$tmp/vanishing.out" 2>"$tmp/vanishing.log" &
    vpid=$!
    pids+=($vpid)
    wait_for_log "$tmp/coordinator.log" "request 'vanishing' of client .* accepted" 30
    sleep 1
    kill -KILL "$vpid"
    wait "$vpid" 2>/dev/null || true
    killed_at=$(date +%s)
    wait_for_log "$tmp/coordinator.log" "request 'vanishing' cancelled: its client is gone" 40
    took=$(($(date +%s) - killed_at))
    echo "the request of the killed client was cancelled ${took} s after the kill"
    # The terminal status follows the final export (a few ms later).
    wait_for_log "$tmp/coordinator.log" "request 'vanishing' CANCELLED" 10
    alive
    ;;
heavy)
    # One request of 1,000 control points (dimension 4,001) and population 4,096: refused by the
    # work quota before anything is allocated for its run (it once took the coordinator to 1.9 GB
    # and slowed every other client 10-15x).
    bound_mb=200
    sed 's/free_control_points: 8 /free_control_points: 1000 /' "$scenario" >"$tmp/heavy.yaml"
    grep -q "free_control_points: 1000" "$tmp/heavy.yaml" || fail "could not make the heavy scenario"
    hostile_run heavy --scenario "$tmp/heavy.yaml" --urdf "$urdf" --seconds 30
    alive
    grep -q "answered: 2 quota: work per iteration" "$tmp/hostile.out" ||
        fail "the heavy request was not refused by the work quota"
    ;;
oversize)
    # Eight requests of 20 MB: refused, and their memory released (peak well under 8 x 20 MB).
    bound_mb=150
    hostile_run oversize --count 8 --scenario "$scenario"
    alive
    ;;
*)
    fail "unknown attack"
    ;;
esac

plan_and_compare after
alive
peak="$(peak_mb "$coordinator")"
echo "$attack: coordinator peak RSS ${peak} MB (bound ${bound_mb} MB)"
[ "$peak" -le "$bound_mb" ] || fail "coordinator peak RSS ${peak} MB over ${bound_mb} MB"
echo "PASS ($attack)"
