"""Link-layer, socket and timing constants shared by the guard's modules."""

import ipaddress


SKIP_CODE = 77
SIMULATE_ENV = "TRAJSWARM_LOOPBACK_GUARD_SIMULATE_NO_CAPTURE"

ETH_P_ALL = 0x0003
ETH_P_IP = 0x0800
ETH_P_IPV6 = 0x86DD
VLAN_ETHERTYPES = (0x8100, 0x88A8)
ARPHRD_ETHER = 1
ARPHRD_LOOPBACK = 772
# Link types whose frames start with an Ethernet header (lo uses one too).
ETHERNET_LIKE = (ARPHRD_ETHER, ARPHRD_LOOPBACK)
PACKET_OUTGOING = 4
SOL_PACKET = 263
PACKET_STATISTICS = 6
SO_ATTACH_FILTER = 26
SO_RCVBUFFORCE = 33
IPPROTO_TCP = 6
IPPROTO_UDP = 17

RTPS_MAGIC = b"RTPS"
# Fast DDS default discovery multicast groups (UDPv4 and UDPv6 transports).
DDS_MULTICAST_GROUPS = ("239.255.0.1", "ff1e::ffff:efff:1")
SNAPLEN = 256
SCAN_SECONDS = 0.2
DEFAULT_MAX_SECONDS = 7200
READY_TIMEOUT_SECONDS = 15
STOP_TIMEOUT_SECONDS = 20
MAX_RECORDED_FRAMES = 20
CONTROL_TIMEOUT_SECONDS = 2.0

# The only network probe() may talk to (TEST-NET-2, RFC 5737), through our own links only.
PROBE_NETWORK = ipaddress.ip_network("198.51.100.0/24")
PROBE_LINK_PREFIX = "tsguard"


class CaptureNotPermitted(Exception):
    """Raw capture is impossible here (no root / CAP_NET_RAW, or no AF_PACKET): a skip."""
