#!/usr/bin/python3
"""Counts the frames on a network namespace's interfaces and those that carry a text, until SIGTERM.

    sniff_for_text.py TEXT OUT_FILE

Run inside the namespace (the LAN test's hub: every frame between the hosts crosses its ports). Writes
"frames N with_text M" to OUT_FILE when stopped. Raw AF_PACKET socket: root, no packages.
"""
import signal
import socket
import sys


def main():
    text, out = sys.argv[1].encode(), sys.argv[2]
    # ETH_P_ALL, not bound: every interface of the namespace (a bridged frame is seen twice).
    sniffer = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
    sniffer.settimeout(0.2)
    counts = {"frames": 0, "with_text": 0}
    running = [True]
    signal.signal(signal.SIGTERM, lambda *_: running.__setitem__(0, False))
    # Ready once bound: the caller waits for this file before starting the deployment.
    with open(out + ".ready", "w") as ready:
        ready.write("bound\n")
    while running[0]:
        try:
            frame = sniffer.recv(65535)
        except socket.timeout:
            continue
        except InterruptedError:
            continue
        counts["frames"] += 1
        if text in frame:
            counts["with_text"] += 1
    with open(out, "w") as result:
        result.write("frames %d with_text %d\n" % (counts["frames"], counts["with_text"]))


if __name__ == "__main__":
    main()
