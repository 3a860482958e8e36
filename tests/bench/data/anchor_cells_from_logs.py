#!/usr/bin/python3
"""Our engine against the best anchor per (scenario, budget), from bench_anchors progress logs.

Usage: anchor_cells_from_logs.py [--ours LABEL] [--anchors LIST] [--seeds N] LOG...

For runs split over several bench_anchors processes (e.g. the anchors once with `--ours none`, ours
in another process): the results are deterministic by seed, so a cell's runs may come from any of
the logs. Prints a markdown table of the medians of every cell that has all N seeds of ours and of
every anchor, whether our median is at or below the best anchor's, and the count of cells met.
Progress lines print costs to 4 decimals: medians are of those. Standard library only.
"""
import argparse
import collections
import re
import statistics

LINE = re.compile(r"\]\s+(\S+)\s+(\d+) evals\s+(\S+)\s+seed\s+(\d+)\s+cost\s+(\S+)(\s+\(infeasible\))?")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ours", default="cmaes")
    parser.add_argument("--anchors", default="cmaes:default,cmaes:2x,de1220:15")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("logs", nargs="+")
    args = parser.parse_args()
    anchors = args.anchors.split(",")
    engines = [args.ours] + anchors
    runs = collections.defaultdict(lambda: collections.defaultdict(dict))
    for log in args.logs:
        with open(log) as f:
            for line in f:
                m = LINE.search(line)
                if m:
                    cell = (m.group(1), int(m.group(2)))
                    runs[cell][m.group(3)][int(m.group(4))] = (float(m.group(5)), not m.group(6))
    print("| scenario, budget | ours " + args.ours + " | " +
          " | ".join("pagmo " + a for a in anchors) + " | ours vs the best anchor | feasible (" +
          ", ".join(engines) + ") |")
    print("|" + "---|" * (len(engines) + 3))
    met = total = 0
    for cell in sorted(runs):
        if any(len(runs[cell].get(e, {})) < args.seeds for e in engines):
            continue
        median = {e: statistics.median(c for c, _ in runs[cell][e].values()) for e in engines}
        feasible = {e: sum(ok for _, ok in runs[cell][e].values()) for e in engines}
        best = min(anchors, key=lambda a: median[a])
        difference = median[args.ours] - median[best]
        at_or_below = difference <= 0
        met += at_or_below
        total += 1
        columns = " | ".join(f"**{median[a]:.4f}**" if a == best else f"{median[a]:.4f}"
                             for a in anchors)
        verdict = "at or below" if at_or_below else "**above**"
        print(f"| {cell[0]}, {cell[1]:,} | {median[args.ours]:.4f} | {columns} | {verdict}: "
              f"{difference:+.4f}, {100 * difference / median[best]:+.1f}% | "
              f"{', '.join(str(feasible[e]) for e in engines)} |")
    print(f"\nCells at or below the best anchor: {met} of {total}.")


if __name__ == "__main__":
    main()
