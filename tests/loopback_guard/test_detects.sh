#!/usr/bin/env bash
# Negative control of the loopback guard: it must fail on RTPS that leaves through a non-loopback
# interface, name the link and the frames, and count exactly what was sent.
#
# Everything happens in a private network namespace (unshare --net) holding only lo and the link
# this test creates, tsguard0 (a dummy interface if the kernel has the driver; it drops every
# frame; else a veth pair tsguard0/tsguard1, both ends in the namespace). Addresses are on
# 198.51.100.0/24 (TEST-NET-2) only. So the datagrams cannot reach the host's interfaces or any
# other host, and the suite-wide guard (host namespace) never sees them; nor do tests that require
# the host to have no 198.51.100.x address (test_dds_profile_guard).
#
# Phases, each with its own daemon and state dir:
#   clean: start, nothing sent, stop -> exit 0 (the guard can pass)
#   leak:  start, 3 RTPS + 1 non-RTPS datagram to 198.51.100.78 via tsguard0, stop -> exit 1,
#          naming tsguard0 and 198.51.100.78; report: exactly 3 RTPS and 4 UDP frames out
#   death: start, SIGKILL the daemon, stop -> exit 1 saying it died
# Exit 77 (ctest: skipped) with the reason without root, namespaces or a creatable link.
# Usage: test_detects.sh GUARD_PY STATE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../support/processes.sh"
py=/usr/bin/python3

if [ "${1:-}" != --in-namespace ]; then
    guard="$1"
    state="$2"
    [ "$(id -u)" = 0 ] || skip "needs root for a network namespace and raw capture (uid $(id -u))"
    command -v ip >/dev/null || skip "iproute2 ('ip') is not installed"
    command -v unshare >/dev/null || skip "unshare (util-linux) is not installed"
    # The probe network must be foreign to this host, or the probe could reach a real address.
    if ip -o addr show | grep -q ' 198\.51\.100\.'; then
        skip "this host has an address in 198.51.100.0/24; refusing to probe that network"
    fi
    unshare --net true 2>/dev/null || skip "cannot create a network namespace (unshare --net)"
    rm -rf "$state"
    mkdir -p "$state"
    host_netns="$(stat -L -c %i /proc/self/ns/net)"
    exec unshare --net bash "$0" --in-namespace "$guard" "$state" "$host_netns"
fi

# --- inside the private namespace ---------------------------------------------------------------
guard="$2"
state="$3"
[ "$(stat -L -c %i /proc/self/ns/net)" != "$4" ] || fail "not in a private network namespace"

cleanup() {
    local status=$?
    trap - EXIT
    local dir pid start_time
    for dir in "$state"/*/; do
        [ -f "$dir/daemon.pid" ] || continue
        "$py" "$guard" status --state-dir "$dir" >/dev/null 2>&1 || continue
        read -r pid start_time <"$dir/daemon.pid"
        kill -KILL "$pid" 2>/dev/null || true
    done
    ip link del tsguard0 2>/dev/null || true
    exit "$status"
}
trap cleanup EXIT

# No IPv6 (no autoconfiguration or MLD frames): only our datagrams move anything.
for c in all default; do echo 1 >"/proc/sys/net/ipv6/conf/$c/disable_ipv6"; done
ip link set lo up
if ip link add tsguard0 type dummy 2>"$state/link_error"; then
    link=dummy
elif ip link add tsguard0 type veth peer name tsguard1 2>>"$state/link_error"; then
    link=veth
else
    skip "cannot create a dummy or veth interface: $(tr '\n' ' ' <"$state/link_error")"
fi
ip addr add 198.51.100.77/32 dev tsguard0
ip link set tsguard0 up
ip route add 198.51.100.78/32 dev tsguard0
if [ "$link" = veth ]; then
    # tsguard1 has no address: it drops what it receives. A permanent neighbour entry sends the
    # datagrams out at once, without ARP.
    ip link set tsguard1 up
    # (ip, not /sys/class/net: sysfs still shows the host's namespace.)
    peer_mac="$(ip -br link show tsguard1 | awk '{ print $3 }')"
    ip neigh replace 198.51.100.78 lladdr "$peer_mac" dev tsguard0 nud permanent
fi
echo "private namespace, link $link: $(ip -br addr show tsguard0)"

start() { "$py" "$guard" start --state-dir "$state/$1" --max-seconds 120; }
stop() { "$py" "$guard" stop --state-dir "$state/$1"; }

# --- clean ---------------------------------------------------------------------------------------
start clean || fail "clean: start exited $?"
sleep 0.5
status=0
stop clean >"$state/clean.out" 2>&1 || status=$?
cat "$state/clean.out"
[ "$status" = 0 ] || fail "clean: stop exited $status with nothing sent"

# --- leak ----------------------------------------------------------------------------------------
start leak || fail "leak: start exited $?"
"$py" "$guard" probe --iface tsguard0 --source 198.51.100.77 --dest 198.51.100.78 --port 7411 \
    --count 3 --kind rtps
"$py" "$guard" probe --iface tsguard0 --source 198.51.100.77 --dest 198.51.100.78 --port 7412 \
    --count 1 --kind plain
status=0
stop leak >"$state/leak.out" 2>&1 || status=$?
cat "$state/leak.out"
[ "$status" = 1 ] || fail "leak: stop exited $status, expected 1"
grep -q '^FAIL: 3 outgoing RTPS/DDS-multicast frames on non-loopback interfaces (tsguard0: 3)' \
    "$state/leak.out" || fail "leak: the verdict does not name tsguard0 with 3 frames"
grep -q 'LEAK tsguard0 out rtps: 198\.51\.100\.77:[0-9]* -> 198\.51\.100\.78:7411' \
    "$state/leak.out" || fail "leak: the offending frames are not listed"
"$py" - "$state/leak/report.json" "$link" <<'PY' || fail "leak: the report's counts are wrong"
import json, sys
report, link = json.load(open(sys.argv[1])), sys.argv[2]
out = report["counts"]["tsguard0"]["out"]
assert (out["rtps"], out["udp"], out["dds_multicast"]) == (3, 4, 0), out
assert report["offending_total"] == 3, report["offending_total"]
assert all(f["dst"] == "198.51.100.78" and f["dport"] == 7411 for f in report["offending"])
assert "lo" not in report["counts"], "lo frames reached the suite-wide socket"
if link == "veth":  # the same frames arrive at the peer: seen, and not counted as leaving
    inbound = report["counts"]["tsguard1"]["in"]
    assert (inbound["rtps"], inbound["udp"]) == (3, 4), inbound
    assert report["counts"]["tsguard1"]["out"]["rtps"] == 0
assert report["kernel"]["drops"] == 0, report["kernel"]
print("leak: report counts 3 RTPS of 4 UDP frames out of tsguard0, lo excluded")
PY

# --- death ---------------------------------------------------------------------------------------
start death || fail "death: start exited $?"
read -r pid _ <"$state/death/daemon.pid"
kill -KILL "$pid"
status=0
stop death >"$state/death.out" 2>&1 || status=$?
cat "$state/death.out"
[ "$status" = 1 ] || fail "death: stop exited $status, expected 1"
grep -q 'died and left no report' "$state/death.out" || fail "death: the verdict does not say so"

echo "PASS: the guard passes when nothing leaves, fails naming the link and frames when RTPS"
echo "      leaves, and fails when its daemon died"
