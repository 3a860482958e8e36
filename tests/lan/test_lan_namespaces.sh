#!/usr/bin/env bash
# LAN deployment through a Fast DDS Discovery Server, between network namespaces.
#
# Four namespaces created (and removed) by this test: a hub holding a bridge, and three "hosts"
# joined to it by veth pairs, with addresses only on those links (10.250.0.0/24):
#   tsw-ds-PID     10.250.0.1  fastdds discovery (server profile) and the plan client
#   tsw-coord-PID  10.250.0.2  trajswarm coordinator
#   tsw-work-PID   10.250.0.3  two trajswarm worker --threads 1
# Every participant uses a profile from deploy/dds/make_lan_profile.sh for its own address.
# Nothing connects these namespaces to the host's: packets cannot leave them, and the test checks
# that anyway (host tx counters unchanged, no multicast sent, no socket bound to 0.0.0.0).
#
# Asserts: the distributed plan's result.json (cost total, decision vector, evaluations) and its
# trajectory.csv and history.csv equal those of `trajswarm plan --in-process` with the same
# request on the host; the veth links carried the traffic (rx/tx counters of every namespace
# moved).
# Exit 77 (ctest: skipped) when network namespaces cannot be created, with the reason.
# With --secure: the same with DDS Security (certificates, governance and permissions made in the
# test's temporary directory by deploy/dds/security/make_security.sh) on the secure named-peers
# LAN profiles (`make_security.sh profile ... lan-peers`): SIMPLE discovery by unicast to the
# three hosts' addresses, no Discovery Server (through one, Debian 12's Fast DDS 2.9.1 never
# completes secure endpoint discovery: docs/deploy.md, "DDS Security"). It also checks that a
# participant without a certificate, on the plain named-peers profile of the client's host,
# is not answered.
# Usage: test_lan_namespaces.sh TRAJSWARM DEPLOY_DIR [--secure]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../support/processes.sh"
cli="$1"
deploy="$2"
secure="${3:-}"
readonly port=11811
# Any domain is private here: the namespaces have their own port space, and the LAN profile has
# no shared-memory transport (the only thing namespaces would share). 240-249, the domains this
# test was assigned, are above the limit of 232 (RTPS ports would overflow 16 bits).
readonly domain=232
readonly scenario="$deploy/scenarios/two_obstacles.yaml"
readonly request=(--scenario "$scenario" --algorithm ga --seed 3 --max-evaluations 2000)

[ "$(id -u)" = 0 ] || skip "creating network namespaces needs root (uid is $(id -u))"
command -v ip >/dev/null || skip "iproute2 ('ip') is not installed"
command -v fastdds >/dev/null || fail "fastdds (package fastdds-tools) is not installed"

ns_ds="tsw-ds-$$"
ns_coord="tsw-coord-$$"
ns_work="tsw-work-$$"
ns_hub="tsw-hub-$$"
hosts=("$ns_ds" "$ns_coord" "$ns_work")
created=()
start_process_test trajswarm_lan 20

# Run first by the frame's cleanup: the processes we started and anything else inside our own
# namespaces (e.g. the fast-discovery-server child of `fastdds discovery`), then the namespaces
# with their veth pairs and the bridge.
process_test_teardown() {
    local ns pid all=()
    # Each once: a second SIGTERM makes a trajswarm process skip its orderly stop.
    while read -r pid; do
        if [ -n "$pid" ]; then all+=("$pid"); fi
    done < <({
        printf '%s\n' "${pids[@]}"
        for ns in "${created[@]}"; do ip netns pids "$ns" 2>/dev/null; done
    } | sort -un)
    stop_processes "${all[@]}"
    pids=()  # reaped: the frame must not signal their numbers again
    for ns in "${created[@]}"; do
        ip -n "$ns" link del tsw0 2>/dev/null || true
        ip netns del "$ns" 2>/dev/null || true
    done
}

# "iface tx_packets" of every non-loopback interface of the caller's network namespace.
host_tx() { awk 'NR > 2 { sub(/:/, " "); if ($1 != "lo") print $1, $11 }' /proc/net/dev; }
# "rx_packets tx_packets" of the namespace's veth end.
link_counters() {
    ip netns exec "$1" awk 'NR > 2 { sub(/:/, " "); if ($1 == "tsw0") print $3, $11 }' /proc/net/dev
}
# IP multicast datagrams the namespace has sent (IpExt OutMcastPkts).
multicast_sent() {
    ip netns exec "$1" awk '$1 == "IpExt:" && !h { for (i = 2; i <= NF; ++i) col[$i] = i; h = 1; next }
        $1 == "IpExt:" { print $col["OutMcastPkts"] }' /proc/net/netstat
}

# --- one-host reference (no DDS at all: --in-process is bit-identical by design) -------------
started=$(now_ms)
"$cli" plan --in-process "${request[@]}" --threads 1 --out "$tmp/one_host" >"$tmp/one_host.json" \
    2>"$tmp/one_host.log" || fail "in-process plan exited $?"
echo "one host: $(cat "$tmp/one_host.json")"

# --- namespaces, bridge, veth pairs ----------------------------------------------------------
if ! ip netns add "$ns_hub" 2>"$tmp/netns_error"; then
    skip "cannot create a network namespace: $(cat "$tmp/netns_error")"
fi
created+=("$ns_hub")
# `ip netns add` can report success yet leave an unusable namespace (e.g. in a chroot, where it
# cannot make / a slave mount: "mount --make-rslave / failed"): probe it before relying on it.
if [ -s "$tmp/netns_error" ] || ! ip netns exec "$ns_hub" true 2>>"$tmp/netns_error"; then
    skip "network namespaces are not usable here: $(tr '\n' ' ' <"$tmp/netns_error")"
fi
for ns in "${hosts[@]}"; do
    ip netns add "$ns" || fail "ip netns add $ns"
    created+=("$ns")
done
for ns in "$ns_hub" "${hosts[@]}"; do
    # No IPv6 autoconfiguration chatter: only our traffic moves the counters.
    ip netns exec "$ns" sh -c 'for c in all default; do
        echo 1 >"/proc/sys/net/ipv6/conf/$c/disable_ipv6"; done'
    ip -n "$ns" link set lo up
done
ip -n "$ns_hub" link add tswbr0 type bridge || skip "cannot create a bridge in a namespace"
ip -n "$ns_hub" link set tswbr0 up
index=1
for ns in "${hosts[@]}"; do
    # Both ends are created inside our namespaces: the host's namespace never sees them.
    ip -n "$ns_hub" link add "tswp$index" type veth peer name tsw0 netns "$ns" ||
        skip "cannot create a veth pair between namespaces"
    ip -n "$ns_hub" link set "tswp$index" master tswbr0 up
    ip -n "$ns" addr add "10.250.0.$index/24" dev tsw0
    ip -n "$ns" link set tsw0 up
    index=$((index + 1))
done

if [ "$secure" = --secure ]; then
    security="$deploy/dds/security/make_security.sh"
    bash "$security" init "$tmp/security" 2>/dev/null || fail "make_security.sh init"
    for role in client coordinator worker; do
        bash "$security" issue "$tmp/security" "$role" "$role" 2>/dev/null || fail "issue $role"
    done
    peers=(10.250.0.1 10.250.0.2 10.250.0.3)
    for client in "client 10.250.0.1 client_ds" "coordinator 10.250.0.2 client_coord" \
        "worker 10.250.0.3 client_work"; do
        set -- $client
        bash "$security" profile "$tmp/security" "$1" lan-peers "$2" "${peers[@]}" \
            >"$tmp/$3.xml" || fail "secure profile of $1"
    done
    "$deploy/dds/make_lan_profile.sh" --peers 10.250.0.1 "${peers[@]}" >"$tmp/plain_ds.xml"
else
    "$deploy/dds/make_lan_profile.sh" --server 10.250.0.1 "$port" >"$tmp/server.xml"
    "$deploy/dds/make_lan_profile.sh" 10.250.0.1 "$port" 10.250.0.1 >"$tmp/client_ds.xml"
    "$deploy/dds/make_lan_profile.sh" 10.250.0.1 "$port" 10.250.0.2 >"$tmp/client_coord.xml"
    "$deploy/dds/make_lan_profile.sh" 10.250.0.1 "$port" 10.250.0.3 >"$tmp/client_work.xml"
fi

declare -A links_before
for ns in "${hosts[@]}"; do links_before[$ns]="$(link_counters "$ns")"; done
host_before="$(host_tx)"

# --- the deployment --------------------------------------------------------------------------
# Every frame between the hosts crosses the hub: count those that carry the scenario's name in
# clear (the request and the Problem carry the scenario text). Plain LAN: some must; secure: none.
readonly needle="name: two_obstacles"
ip netns exec "$ns_hub" "$py" "$(dirname "${BASH_SOURCE[0]}")/sniff_for_text.py" "$needle" \
    "$tmp/sniff.txt" 2>"$tmp/sniff.log" &
sniff_pid=$!
pids+=($sniff_pid)
for _ in $(seq 50); do [ -f "$tmp/sniff.txt.ready" ] && break; sleep 0.1; done
[ -f "$tmp/sniff.txt.ready" ] || fail "the frame counter did not start: $(cat "$tmp/sniff.log")"

started_cluster=$(now_ms)
if [ "$secure" != --secure ]; then
    ip netns exec "$ns_ds" fastdds discovery -x "trajswarm_discovery_server@$tmp/server.xml" \
        >"$tmp/discovery.log" 2>&1 &
    pids+=($!)
    for _ in $(seq 100); do
        grep -q "Server is running" "$tmp/discovery.log" && break
        kill -0 "${pids[-1]}" 2>/dev/null || fail "the discovery server exited"
        sleep 0.1
    done
    grep -q "Server is running" "$tmp/discovery.log" || fail "the discovery server did not start"
fi

ip netns exec "$ns_coord" "$cli" coordinator --domain "$domain" --profile "$tmp/client_coord.xml" \
    --state-dir "$tmp/state" >"$tmp/coordinator.log" 2>&1 &
pids+=($!)
for n in 1 2; do
    ip netns exec "$ns_work" "$cli" worker --threads 1 --name "lan-worker-$n" --domain "$domain" \
        --profile "$tmp/client_work.xml" >"$tmp/worker$n.log" 2>&1 &
    pids+=($!)
done
# Both workers discovered through the server (only the server knows where they are).
wait_for_count "$tmp/coordinator.log" "worker 'lan-worker-[12]' joined" 2 \
    "the coordinator did not see both workers within 30 s"
echo "discovery: the coordinator sees both workers $(seconds_since "$started_cluster") s after start"

if [ "$secure" = --secure ]; then
    # A participant without a certificate, next to the client: the coordinator must not answer it.
    ip netns exec "$ns_ds" "$cli" plan "${request[@]}" --timeout 15 --coordinator-wait 10 \
        --domain "$domain" --profile "$tmp/plain_ds.xml" --out "$tmp/plain" \
        >"$tmp/plain.json" 2>"$tmp/plain.log" &
    plain_pid=$!
    pids+=($plain_pid)
fi

started_lan=$(now_ms)
# In the background, so that INT/TERM reach the trap at once. Every wait of this test is bounded
# (10 + 30 + 90 + 10 + 9 s): it ends, cleanup included, before ctest's 180 s would kill it.
ip netns exec "$ns_ds" "$cli" plan "${request[@]}" --timeout 90 --domain "$domain" \
    --profile "$tmp/client_ds.xml" --out "$tmp/lan" >"$tmp/lan.json" 2>"$tmp/plan.log" &
pids+=($!)
plan_status=0
wait "${pids[-1]}" || plan_status=$?
[ "$plan_status" = 0 ] || fail "distributed plan exited $plan_status"
echo "LAN: $(cat "$tmp/lan.json") ($(seconds_since "$started_lan") s)"

# Both workers, in their own namespace, evaluated batches of this request.
answered=""
for _ in $(seq 50); do
    answered="$(grep -o "answered by .*" "$tmp/coordinator.log" || true)"
    [ -n "$answered" ] && break
    sleep 0.1
done
echo "coordinator: request $answered"
for n in 1 2; do
    [[ "$answered" =~ lan-worker-$n=[1-9] ]] || fail "lan-worker-$n evaluated no batch"
done

# --- results: the same as on one host ---------------------------------------------------------
"$py" - "$tmp/one_host/result.json" "$tmp/lan/result.json" <<'PY' || fail "results differ"
import json, sys
one, lan = (json.load(open(p)) for p in sys.argv[1:3])
for key in ("scenario", "algorithm", "seed", "evaluations", "stop_reason", "feasible"):
    assert one[key] == lan[key], (key, one[key], lan[key])
assert one["cost"]["total"] == lan["cost"]["total"], (one["cost"]["total"], lan["cost"]["total"])
assert one["x"] == lan["x"], "decision vectors differ"
print("results: cost total %.17g, %d evaluations, identical decision vector"
      % (lan["cost"]["total"], lan["evaluations"]))
PY
for file in trajectory.csv history.csv; do
    cmp -s "$tmp/one_host/$file" "$tmp/lan/$file" || fail "$file differs from the one-host run"
done
echo "results: trajectory.csv and history.csv identical to the one-host run"
if [ "$secure" = --secure ]; then
    plain_status=0
    wait "$plain_pid" || plain_status=$?
    [ "$plain_status" != 0 ] || fail "a plan without a certificate was served"
    grep -q "no coordinator has answered" "$tmp/plain.log" ||
        fail "the uncertified plan did not fail for want of a coordinator: $(tail -2 "$tmp/plain.log")"
    accepted="$(grep -c "' accepted: " "$tmp/coordinator.log" || true)"
    [ "$accepted" = 1 ] || fail "the coordinator accepted $accepted requests, not only the secure client's"
    echo "security: a plan without a certificate got no answer (exit $plain_status)"
fi

# --- where the packets went -------------------------------------------------------------------
kill -TERM "$sniff_pid"
wait "$sniff_pid" || fail "the frame counter failed: $(cat "$tmp/sniff.log")"
read -r _ frames _ with_text <"$tmp/sniff.txt"
echo "hub: $frames frames, $with_text carrying '$needle' in clear"
[ "$frames" -gt 100 ] || fail "the hub saw only $frames frames: the count proves nothing"
if [ "$secure" = --secure ]; then
    [ "$with_text" = 0 ] || fail "$with_text frames carried the scenario in clear under DDS Security"
else
    [ "$with_text" -gt 0 ] || fail "no frame carried the scenario in clear: the secure check would prove nothing"
fi
# The links carried the deployment's traffic, in every namespace and both directions.
for ns in "${hosts[@]}"; do
    read -r rx0 tx0 <<<"${links_before[$ns]}"
    read -r rx1 tx1 <<<"$(link_counters "$ns")"
    echo "veth $ns: rx $rx0 -> $rx1, tx $tx0 -> $tx1 packets"
    [ "$rx1" -gt "$rx0" ] && [ "$tx1" -gt "$tx0" ] || fail "no traffic on the veth link of $ns"
    mcast="$(multicast_sent "$ns")"
    [ "$mcast" = 0 ] || fail "$ns sent $mcast multicast datagrams"
    # Every socket bound to one definite address of this namespace (none to 0.0.0.0).
    bad="$(ip netns exec "$ns" ss -H -u -t -a -n | awk '{ print $5 }' |
        grep -v -E '^(10\.250\.0\.[123]|127\.0\.0\.1):[0-9]+$' || true)"
    [ -z "$bad" ] || fail "$ns has sockets bound elsewhere: $bad"
done

# The host's real interfaces sent nothing during the run. Background traffic of other users can
# move a counter once; a leak would move it in every window (discovery announces continuously),
# so a moved counter is re-checked over quiet windows while the deployment keeps running.
host_after="$(host_tx)"
if [ "$host_before" != "$host_after" ]; then
    echo "host counters moved during the run (background traffic?):"
    diff <(echo "$host_before") <(echo "$host_after") || true
    clean=0
    for window in 1 2 3; do
        before="$(host_tx)"
        link_before="$(link_counters "$ns_coord")"
        sleep 3
        [ "$(link_counters "$ns_coord")" != "$link_before" ] ||
            fail "no traffic on the links during window $window: the re-check would prove nothing"
        if [ "$(host_tx)" = "$before" ]; then
            clean=1
            echo "host: counters unchanged during window $window while the deployment talked"
            break
        fi
    done
    [ "$clean" = 1 ] || fail "the host's non-loopback interfaces transmitted in every window"
else
    echo "host: non-loopback tx counters unchanged: $(tr '\n' ' ' <<<"$host_after")"
fi
echo "PASS in $(seconds_since "$started") s"
