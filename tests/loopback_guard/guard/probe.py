"""The probe for test_detects.sh: datagrams through one of our links, to TEST-NET-2 only."""

import ipaddress
import socket

from .constants import PROBE_LINK_PREFIX, PROBE_NETWORK, RTPS_MAGIC


def cmd_probe(args):
    """Datagrams from --source to --dest through --iface, both in 198.51.100.0/24 and the link one
    of ours (tsguard*): never anything else."""
    source, dest = ipaddress.ip_address(args.source), ipaddress.ip_address(args.dest)
    if source not in PROBE_NETWORK or dest not in PROBE_NETWORK:
        print("refused: probe addresses must be in %s" % PROBE_NETWORK)
        return 2
    if not args.iface.startswith(PROBE_LINK_PREFIX):
        print("refused: probe link must be one of ours (%s*), not %s" % (PROBE_LINK_PREFIX,
                                                                       args.iface))
        return 2
    # Only in a namespace holding nothing but lo and our links (test_detects.sh makes one with
    # unshare --net): a real interface there means this is not that namespace.
    foreign = [name for _, name in socket.if_nameindex()
               if name != "lo" and not name.startswith(PROBE_LINK_PREFIX)]
    if foreign:
        print("refused: this network namespace has other interfaces (%s); probe runs only in a "
              "private one with nothing but lo and %s* links" % (", ".join(foreign),
                                                                PROBE_LINK_PREFIX))
        return 2
    payload = (RTPS_MAGIC if args.kind == "rtps" else b"XRTP") + b"\x02\x03trajswarm-guard-probe"
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        # Bound to the link: the kernel cannot route it anywhere else.
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_BINDTODEVICE, args.iface.encode())
        sock.bind((str(source), 0))
        for _ in range(args.count):
            sock.sendto(payload, (str(dest), args.port))
    finally:
        sock.close()
    print("sent %d %s datagrams %s -> %s:%d via %s" % (args.count, args.kind, source, dest,
                                                     args.port, args.iface))
    return 0
