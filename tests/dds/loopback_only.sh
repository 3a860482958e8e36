#!/usr/bin/env bash
# DDS traffic stays on loopback.
#   1. Host: the real profile (deploy/dds/loopback.xml) runs a coordinator/worker exchange; the
#      tx_packets counters of every non-loopback interface must not move, and each peer checks
#      that all its sockets are bound to 127.x (dds_peer fails otherwise).
#   2. Isolated network namespace (root only): lo plus a veth pair, no background traffic at all.
#      The same exchange must leave the veth counters exactly unchanged, and a deliberately
#      non-loopback probe participant must move them (positive control: the check can fail).
# Usage: loopback_only.sh DDS_PEER PROFILE_DIR
set -euo pipefail
peer="$1"
profile_dir="$2"
unset TRAJSWARM_DDS_PROFILE  # the shipped profile, nothing else

# "iface packets" per non-loopback interface, from the caller's network namespace.
tx_counters() {
    awk 'NR > 2 { sub(/:/, " "); if ($1 != "lo") print $1, $11 }' /proc/net/dev
}

# Background traffic (other users of the machine) can move a counter during one attempt; a leaking
# DDS profile moves it on every attempt (discovery announces continuously). Pass on a clean one.
host_ok=0
for attempt in 1 2 3; do
    before="$(tx_counters)"
    "$peer" coordinator --domain 202 --batches 20 --burst 10
    after="$(tx_counters)"
    if [ "$before" = "$after" ]; then
        host_ok=1
        echo "host: non-loopback tx counters unchanged during the exchange (attempt $attempt)"
        break
    fi
    echo "host: counters moved during attempt $attempt:"
    diff <(echo "$before") <(echo "$after") || true
    sleep 1
done
if [ "$host_ok" != 1 ]; then
    echo "FAIL: non-loopback interfaces transmitted during every DDS exchange" >&2
    exit 1
fi

if [ "$(id -u)" != 0 ] || ! command -v ip >/dev/null || ! unshare --net true 2>/dev/null; then
    echo "netns part skipped: needs root, iproute2 and unshare --net"
    exit 0
fi

unshare --net bash -s "$peer" "$profile_dir/netns_probe.xml" <<'NETNS'
set -euo pipefail
peer="$1"
probe_profile="$2"
# No IPv6 autoconfiguration chatter on the veth pair: its counters must be still on their own.
echo 1 > /proc/sys/net/ipv6/conf/all/disable_ipv6
echo 1 > /proc/sys/net/ipv6/conf/default/disable_ipv6
ip link set lo up
if ! ip link add tsveth0 type veth peer name tsveth1; then
    echo "netns part skipped: cannot create a veth pair"
    exit 0
fi
ip addr add 10.254.0.1/24 dev tsveth0
ip link set tsveth0 up
ip link set tsveth1 up
counters() { awk 'NR > 2 { sub(/:/, " "); if ($1 != "lo") print $1, $11 }' /proc/net/dev; }
sleep 0.3
idle_before="$(counters)"; sleep 1; idle_after="$(counters)"
if [ "$idle_before" != "$idle_after" ]; then
    echo "FAIL: namespace not quiet: $idle_before -> $idle_after" >&2
    exit 1
fi

before="$(counters)"
"$peer" coordinator --domain 203 --batches 20 --burst 10
after="$(counters)"
if [ "$before" != "$after" ]; then
    echo "FAIL: the loopback profile transmitted on a non-loopback interface:" >&2
    diff <(echo "$before") <(echo "$after") >&2 || true
    exit 1
fi
echo "netns: veth tx counters unchanged during the exchange: $(echo $after)"

before="$(counters)"
"$peer" probe --domain 204 --profile "$probe_profile" \
    --participant-profile trajswarm_test_netns_probe --seconds 1.5
after="$(counters)"
if [ "$before" = "$after" ]; then
    echo "FAIL: positive control: a non-loopback participant did not move the counters" >&2
    exit 1
fi
echo "netns: positive control moved the counters: $(echo $before) -> $(echo $after)"
NETNS
