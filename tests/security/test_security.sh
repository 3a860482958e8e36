#!/usr/bin/env bash
# One DDS Security case (issue 15, item 7) on its own DDS domain, loopback transports only.
# Certificates, governance and permissions are made by deploy/dds/security/make_security.sh demo
# in this test's temporary directory; the coordinator and the workers run on the secure loopback
# profiles of their role. Cases:
#   no_certificate       a participant on the plain loopback profile (no certificate) reads
#                        every topic and writes requests and heartbeats while a secure plan
#                        runs: it receives no sample, matches no endpoint, discovers no
#                        endpoint; the coordinator never hears of it; a plain `trajswarm plan`
#                        gets no answer; the secure plan's result is the in-process one
#   worker_cannot_publish_status
#                        with the worker certificate, Fast DDS refuses a PlanStatus writer;
#                        the same certificate's heartbeats make the coordinator register it
#                        (the control); with permissions the holder signed itself (granting
#                        the coordinator's topics) the writer exists but no secure participant
#                        matches it, and a secure plan's result is the in-process one
#   client_cannot_publish_answers
#                        the same with the client certificate and EvaluationBatch (control:
#                        its PlanRequest reaches the coordinator)
#   plan_end_to_end      a coordinator, two workers and a client, each on its role's secure
#                        profile: the result files are identical to `plan --in-process`
#   revoked_certificate  a client certificate revoked (make_security.sh revoke) before the
#                        services start, its holder keeping the permissions file and CRL of
#                        before: its plan is not answered; another client's is
#   one_coordinator      a plain coordinator (named "coordinator", no certificate) is on the
#                        domain before the secure one starts: the secure one serves anyway;
#                        a second secure coordinator refuses to start, naming the first; a
#                        participant named "coordinator" with a client certificate is not
#                        counted as one; a secure plan is answered once, with the in-process
#                        result
# Usage: test_security.sh CASE DOMAIN TRAJSWARM PROBE DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/case_test.sh" "$@"
probe="$program"
readonly plain_profile="$deploy/dds/loopback.xml"
readonly scenario="$deploy/scenarios/two_obstacles.yaml"
readonly request=(--scenario "$scenario" --algorithm ga --seed 7 --max-evaluations 2000)
start_process_test trajswarm_security 30 "$domain"

# The value of KEY in the probe's one-line report $1.
field() { sed -n "s/.*\b$2=\([^ ]*\).*/\1/p" "$1"; }

# Runs the probe (arguments: ACTION ... --profile F ...) into $tmp/NAME.out; returns its status.
probe_run() {
    local name="$1"
    shift
    local code=0
    "$probe" "$@" --domain "$domain" >"$tmp/$name.out" 2>"$tmp/$name.log" || code=$?
    return "$code"
}

# A secure client plan, compared with the in-process reference.
secure_plan_and_compare() {
    local out="$tmp/$1"
    "$cli" plan "${request[@]}" --domain "$domain" --profile "$sec/client/loopback.xml" \
        --timeout 60 --out "$out" >"$tmp/$1.out" 2>"$tmp/$1.log" || fail "secure client '$1' exited $?"
    expect_same_result "$tmp/ref" "$out" "client '$1'"
}

# expect_unanswered NAME PROFILE TIMEOUT WHO: a client plan on PROFILE gets no answer within
# TIMEOUT s (exit 5, saying so); WHO names the client in the failure.
expect_unanswered() {
    local code=0
    "$cli" plan "${request[@]}" --domain "$domain" --profile "$2" --timeout "$3" \
        --out "$tmp/$1" >"$tmp/$1.out" 2>"$tmp/$1.log" || code=$?
    [ "$code" = 5 ] || fail "$4: exit $code, expected 5 (no coordinator answered)"
    grep -q "no coordinator answered on domain $domain within the --timeout" "$tmp/$1.log" ||
        fail "$4 did not report that no coordinator answered"
}

# A profile for the certificate of NAME whose permissions the holder signed itself: the grant of
# FROM_NAME (which comes before NAME's in permissions.xml, so it is the one taken) is given NAME's
# subject, and governance and permissions are signed by a CA of the holder's own.
rogue_profile() {
    local name="$1" from="$2" rogue="$tmp/rogue_$1"
    mkdir -p "$rogue"
    openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$rogue/ca.key" 2>/dev/null
    openssl req -x509 -new -key "$rogue/ca.key" -sha256 -days 30 -subj "/O=rogue/CN=rogue CA" \
        -out "$rogue/ca.pem" 2>/dev/null
    local from_subject to_subject
    from_subject="$(openssl x509 -in "$sec/$from/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
    to_subject="$(openssl x509 -in "$sec/$name/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
    sed "s|<subject_name>$from_subject</subject_name>|<subject_name>$to_subject</subject_name>|" \
        "$sec/permissions.xml" >"$rogue/permissions.xml"
    grep -c "<subject_name>$to_subject</subject_name>" "$rogue/permissions.xml" | grep -q 2 ||
        fail "rogue permissions: no grant of $from to take over"
    openssl smime -sign -text -in "$rogue/permissions.xml" -out "$rogue/permissions.p7s" \
        -signer "$rogue/ca.pem" -inkey "$rogue/ca.key" 2>/dev/null
    openssl smime -sign -text -in "$deploy/dds/security/governance.xml" -out "$rogue/governance.p7s" \
        -signer "$rogue/ca.pem" -inkey "$rogue/ca.key" 2>/dev/null
    sed -e "s|file://$sec/ca/permissions_ca.pem|file://$rogue/ca.pem|" \
        -e "s|file://$sec/governance.p7s|file://$rogue/governance.p7s|" \
        -e "s|file://$sec/permissions.p7s|file://$rogue/permissions.p7s|" \
        "$sec/$name/loopback.xml" >"$rogue/loopback.xml"
    grep -q "file://$rogue/permissions.p7s" "$rogue/loopback.xml" || fail "rogue profile not made"
    echo "$rogue/loopback.xml"
}

# A writer the certificate's permissions do not allow: refused by Fast DDS (probe exit 3).
expect_refused() {
    local name="$1" topic="$2" profile="$3" code=0
    probe_run "$name" publish "$topic" --profile "$profile" --seconds 1 --name "$name" || code=$?
    [ "$code" = 3 ] || fail "$name: a $topic writer was not refused (probe exit $code)"
    grep -q "refused=trajswarm/$topic" "$tmp/$name.out" || fail "$name: no refusal reported"
}

# A writer with self-signed permissions, publishing while a secure client plans: no secure
# participant may match it, and the plan's result must be the in-process one.
expect_unmatched_during_plan() {
    local name="$1" topic="$2" profile="$3"
    "$probe" publish "$topic" --profile "$profile" --seconds 12 --name "$name" --domain "$domain" \
        >"$tmp/$name.out" 2>"$tmp/$name.log" &
    local ppid=$!
    pids+=($ppid)
    secure_plan_and_compare "victim"
    local code=0
    wait "$ppid" || code=$?
    [ "$code" = 0 ] || fail "$name: the probe exited $code (its own permissions should allow $topic)"
    [ "$(field "$tmp/$name.out" matched)" = 0 ] ||
        fail "$name: a secure participant matched the $topic writer with forged permissions ($(cat "$tmp/$name.out"))"
    [ "$(field "$tmp/$name.out" written)" -gt 0 ] || fail "$name: the probe wrote nothing"
}

sec="$tmp/sec"
bash "$deploy/dds/security/make_security.sh" demo "$sec" 2>"$tmp/make_security.log" ||
    fail "make_security.sh demo failed"
if [ "$case_name" = revoked_certificate ]; then
    # What the revoked holder keeps: its key and certificate, the permissions granting it, the
    # CRL of before. The services read the new CRL and permissions at start-up.
    make_security() { bash "$deploy/dds/security/make_security.sh" "$@" 2>>"$tmp/make_security.log"; }
    make_security issue "$sec" client revoked || fail "issue failed"
    make_security profile "$sec" revoked loopback >"$tmp/revoked.xml" || fail "profile failed"
    cp "$sec/permissions.p7s" "$tmp/old_permissions.p7s"
    cp "$sec/identity_crl.pem" "$tmp/old_crl.pem"
    make_security revoke "$sec" revoked || fail "revoke failed"
    sed -i -e "s|file://$sec/permissions.p7s|file://$tmp/old_permissions.p7s|" \
        -e "s|file://$sec/identity_crl.pem|file://$tmp/old_crl.pem|" "$tmp/revoked.xml"
    grep -q "file://$tmp/old_permissions.p7s" "$tmp/revoked.xml" || fail "revoked profile not made"
    openssl crl -in "$sec/identity_crl.pem" -noout -text | grep -q "Serial Number" ||
        fail "the CRL lists no revoked certificate"
fi
for role in coordinator worker client; do
    [ -r "$sec/$role/loopback.xml" ] || fail "no secure profile for $role"
done

"$cli" plan --in-process "${request[@]}" --threads 1 --out "$tmp/ref" >"$tmp/ref.out" \
    2>"$tmp/ref.log" || fail "in-process reference exited $?"

if [ "$case_name" = one_coordinator ]; then
    # Names are not evidence under DDS Security: a plain participant named "coordinator" that
    # the secure coordinator discovers (SPDP is in clear) must not keep it from starting.
    "$cli" coordinator --domain "$domain" --profile "$plain_profile" --state-dir "$tmp/plain_state" \
        >"$tmp/plain_coordinator.out" 2>"$tmp/plain_coordinator.log" &
    plain_coordinator=$!
    pids+=($plain_coordinator)
    wait_for_log "$tmp/plain_coordinator.log" "coordinator serving" 20
fi
"$cli" coordinator --domain "$domain" --profile "$sec/coordinator/loopback.xml" \
    --state-dir "$tmp/state" >"$tmp/coordinator.out" 2>"$tmp/coordinator.log" &
coordinator=$!
pids+=($coordinator)
workers=1
[ "$case_name" = plan_end_to_end ] && workers=2
for w in $(seq "$workers"); do
    "$cli" worker --domain "$domain" --profile "$sec/worker/loopback.xml" --threads 1 \
        --name "worker$w" >"$tmp/worker$w.out" 2>"$tmp/worker$w.log" &
    pids+=($!)
done
wait_for_log "$tmp/coordinator.log" "coordinator serving" 20
for w in $(seq "$workers"); do
    wait_for_log "$tmp/coordinator.log" "worker 'worker$w' joined" 20
done

case "$case_name" in
no_certificate)
    "$probe" intrude --profile "$plain_profile" --seconds 10 --name intruder --domain "$domain" \
        >"$tmp/intruder.out" 2>"$tmp/intruder.log" &
    ipid=$!
    pids+=($ipid)
    sleep 1
    secure_plan_and_compare victim
    code=0
    wait "$ipid" || code=$?
    [ "$code" = 0 ] || fail "the intruder probe exited $code"
    for key in samples matched endpoints; do
        [ "$(field "$tmp/intruder.out" $key)" = 0 ] ||
            fail "the participant without a certificate got $key: $(cat "$tmp/intruder.out")"
    done
    ! grep -q intruder "$tmp/coordinator.log" ||
        fail "the coordinator heard of the participant without a certificate"
    # A plain client is not answered (its request never reaches the coordinator).
    expect_unanswered plain "$plain_profile" 4 "a client without a certificate"
    ;;
worker_cannot_publish_status)
    expect_refused worker_status_writer plan_status "$sec/worker/loopback.xml"
    # Control: the same certificate may send heartbeats, and the coordinator takes them.
    probe_run heartbeat publish worker_status --profile "$sec/worker/loopback.xml" \
        --seconds 4 --name probe-worker || fail "the worker-certificate heartbeat probe failed"
    [ "$(field "$tmp/heartbeat.out" matched)" -ge 1 ] || fail "the heartbeat writer matched nobody"
    wait_for_log "$tmp/coordinator.log" "worker 'probe-worker' joined" 5
    expect_unmatched_during_plan forged_status plan_status "$(rogue_profile worker coordinator)"
    ;;
client_cannot_publish_answers)
    expect_refused client_answer_writer evaluation_batch "$sec/client/loopback.xml"
    # Control: the client certificate may send requests, and the coordinator reads them.
    probe_run request publish plan_request --profile "$sec/client/loopback.xml" --seconds 3 \
        --name probe-client || fail "the client-certificate request probe failed"
    [ "$(field "$tmp/request.out" matched)" -ge 1 ] || fail "the request writer matched nobody"
    wait_for_log "$tmp/coordinator.log" "probe-client-request" 5
    expect_unmatched_during_plan forged_answers evaluation_batch "$(rogue_profile client worker)"
    ;;
plan_end_to_end)
    secure_plan_and_compare secure
    ;;
revoked_certificate)
    expect_unanswered revoked "$tmp/revoked.xml" 5 "the revoked client"
    secure_plan_and_compare valid
    ;;
one_coordinator)
    grep -q "another coordinator (participant" "$tmp/coordinator.log" &&
        fail "the secure coordinator counted the plain one: $(grep -m1 "another coordinator" "$tmp/coordinator.log")"
    guid="$(sed -n 's/.*another coordinator (participant \([0-9a-f.]*\)) joined this domain.*/\1/p' \
        "$tmp/plain_coordinator.log" | head -1)"
    [ -n "$guid" ] || fail "control: the plain coordinator never saw the secure one"
    code=0
    "$cli" coordinator --domain "$domain" --profile "$sec/coordinator/loopback.xml" \
        --state-dir "$tmp/state2" >"$tmp/second.out" 2>"$tmp/second.log" || code=$?
    [ "$code" = 1 ] || fail "a second secure coordinator exited $code, not 1"
    grep -q "another coordinator (participant $guid) is serving DDS domain $domain; refusing" \
        "$tmp/second.log" || fail "the second secure coordinator did not name the first: $(cat "$tmp/second.log")"
    bash "$deploy/dds/security/make_security.sh" profile "$sec" client loopback \
        >"$tmp/client_named_coordinator.xml" 2>>"$tmp/make_security.log"
    code=0
    "$cli" coordinator --domain "$domain" --profile "$tmp/client_named_coordinator.xml" \
        --state-dir "$tmp/state3" >"$tmp/impostor.out" 2>"$tmp/impostor.log" || code=$?
    wait_for_log "$tmp/coordinator.log" "is named 'coordinator' but its certificate is not a coordinator's" 10
    impostor="$(sed -n "s/.*participant \([0-9a-f.]*\) is named 'coordinator' but.*/\1/p" \
        "$tmp/coordinator.log" | head -1)"
    ! grep -q "another coordinator (participant $impostor)" "$tmp/coordinator.log" ||
        fail "the secure coordinator counted the client certificate named 'coordinator'"
    # It saw the second secure coordinator (a real one) join, and nothing else.
    [ "$(grep -c "another coordinator (participant" "$tmp/coordinator.log")" = 1 ] ||
        fail "the secure coordinator counted more than the second secure one: $(grep "another coordinator (participant" "$tmp/coordinator.log")"
    secure_plan_and_compare after
    kill -0 "$plain_coordinator" 2>/dev/null || fail "the plain coordinator died"
    ;;
*)
    fail "unknown case"
    ;;
esac
kill -0 "$coordinator" 2>/dev/null || fail "the coordinator died"
echo "PASS ($case_name)"
