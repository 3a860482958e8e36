#!/usr/bin/python3
"""Best known cost per scenario from bench_anchors progress logs (its stderr), as best_known.tsv.

Usage: best_known_from_logs.py --note TEXT LOG[=QUALIFIER]... > tests/bench/data/best_known.tsv

QUALIFIER is appended to our engines' labels of that log (e.g. "(active=0)" for a run made
before a default changed, whose label alone would name today's default).

Every progress line names the scenario, budget, engine, seed and the run's score (lowest cost of
its first `budget` evaluations, printed to 4 decimals); the lowest feasible score per scenario over
all the logs is the scenario's best known cost. Standard library only.
"""
import argparse
import re
import sys

LINE = re.compile(r"\]\s+(\S+)\s+(\d+) evals\s+(\S+)\s+seed\s+(\d+)\s+cost\s+(\S+)(\s+\(infeasible\))?")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--note", required=True, help="where the runs come from (last column)")
    parser.add_argument("logs", nargs="+")
    args = parser.parse_args()
    best = {}
    for argument in args.logs:
        log, _, qualifier = argument.partition("=")
        with open(log) as f:
            for line in f:
                m = LINE.search(line)
                if not m or m.group(6):
                    continue
                scenario, budget, engine, seed, cost = m.group(1, 2, 3, 4, 5)
                # Ours are printed bare (cmaes), anchors as ALGORITHM:POPULATION (cmaes:2x).
                if ":" in engine and "=" not in engine:
                    engine = "pagmo " + engine
                else:
                    engine = "ours " + engine + (" " + qualifier if qualifier else "")
                if scenario not in best or float(cost) < best[scenario][0]:
                    best[scenario] = (float(cost), engine, seed, budget)
    if not best:
        sys.exit("best_known_from_logs.py: no progress line in the logs")
    print("# Best known cost per scenario (issue 16, item 4), read by bench_anchors for its gap column.")
    print("# Lowest feasible score of any bench_anchors run listed in docs/algorithms.md; regenerate with")
    print("# tests/bench/data/best_known_from_logs.py when the cost changes (the figures are of one cost).")
    print("# scenario\tcost\talgorithm\tseed\tevaluations\tsource")
    for scenario in sorted(best):
        cost, engine, seed, budget = best[scenario]
        print(f"{scenario}\t{cost:.4f}\t{engine}\t{seed}\t{budget}\t{args.note}")


if __name__ == "__main__":
    main()
