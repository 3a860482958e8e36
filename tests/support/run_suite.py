#!/usr/bin/python3
"""Plans every scenario of the suite with GA, PSO and SA, seeds 1-3, and checks every result
independently (check_trajectory.py). Fails (exit 1) unless

  * every run whose result.json says feasible is confirmed by the independent check,
  * at least 95% of the runs are feasible,
  * exported duration / cost execution time has median <= 1.03 and maximum <= 1.10 over the
    feasible runs (an infeasible run holds its failed samples, so its exported path is not the
    path the cost timed; the all-run figures are printed too).

Usage: run_suite.py TRAJSWARM_CLI DEPLOY_DIR OUT_DIR [--jobs N] [--table FILE] [--seeds N]
                    [--reuse]   (re-check the runs already in OUT_DIR instead of planning them)
The table (markdown, one row per scenario) is what docs/results.md shows.
"""
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ALGORITHMS = ["ga", "pso", "sa"]


def scenarios(deploy):
    shipped = [os.path.join(deploy, "scenarios", n + ".yaml") for n in ("free", "one_obstacle", "two_obstacles")]
    folder = os.path.join(deploy, "scenarios", "suite")
    suite = sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".yaml"))
    return shipped + suite


def run_one(cli, scenario, algorithm, seed, out, reuse=False):
    name = os.path.splitext(os.path.basename(scenario))[0]
    directory = os.path.join(out, "%s_%s_%d" % (name, algorithm, seed))
    result_file = os.path.join(directory, "result.json")
    if reuse and os.path.exists(result_file):
        # Re-check an earlier run's files (the exit status is the one its verdict implies).
        with open(result_file) as f:
            returncode = 0 if json.load(f)["feasible"] else 3
        row = {"scenario": name, "algorithm": algorithm, "seed": seed, "exit": returncode}
    else:
        plan = subprocess.run([cli, "plan", "--in-process", "--threads", "1", "--scenario",
                               scenario, "--algorithm", algorithm, "--seed", str(seed), "--out",
                               directory], capture_output=True, text=True)
        row = {"scenario": name, "algorithm": algorithm, "seed": seed, "exit": plan.returncode}
        if plan.returncode not in (0, 3):
            row["error"] = plan.stderr.strip().splitlines()[-1:] or ["?"]
            return row
    check = subprocess.run(["/usr/bin/python3", os.path.join(HERE, "check_trajectory.py"), scenario,
                            directory, "--json"], capture_output=True, text=True)
    if check.returncode == 2:
        row["error"] = ["checker: " + check.stderr.strip()]
        return row
    report = json.loads(check.stdout)
    with open(os.path.join(directory, "result.json")) as f:
        result = json.load(f)
    row.update({
        "feasible": report["claimed_feasible"],
        "confirmed": report["confirmed"],
        "failures": report["failures"],
        "exit_matches": (plan.returncode == 0) == report["claimed_feasible"],
        "ratio": result["trajectory"]["time_ratio"],
        "cost": result["cost"]["total"],
        "duration": result["trajectory"]["exported_duration_s"],
        "reasons": result.get("infeasible_reasons", []),
    })
    return row


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    cli, deploy, out = argv[1], argv[2], argv[3]
    jobs = int(argv[argv.index("--jobs") + 1]) if "--jobs" in argv else 2
    seeds = int(argv[argv.index("--seeds") + 1]) if "--seeds" in argv else 3
    table_file = argv[argv.index("--table") + 1] if "--table" in argv else None
    reuse = "--reuse" in argv
    os.makedirs(out, exist_ok=True)
    work = [(s, a, seed) for s in scenarios(deploy) for a in ALGORITHMS for seed in range(1, seeds + 1)]
    rows = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_one, cli, s, a, seed, out, reuse) for s, a, seed in work]
        for i, f in enumerate(concurrent.futures.as_completed(futures)):
            row = f.result()
            rows.append(row)
            state = "error" if "error" in row else ("feasible" if row["feasible"] else "infeasible")
            print("[%3d/%d] %s %s seed %d: %s%s" % (i + 1, len(work), row["scenario"], row["algorithm"],
                  row["seed"], state, "" if "error" in row else " ratio %.4f" % row["ratio"]), flush=True)
    rows.sort(key=lambda r: (r["scenario"], r["algorithm"], r["seed"]))

    errors = [r for r in rows if "error" in r]
    done = [r for r in rows if "error" not in r]
    feasible = [r for r in done if r["feasible"]]
    unconfirmed = [r for r in feasible if not r["confirmed"]]
    wrong_exit = [r for r in done if not r["exit_matches"]]
    ratios = [r["ratio"] for r in done]
    feasible_ratios = [r["ratio"] for r in feasible]
    summary = {
        "runs": len(rows), "errors": len(errors), "feasible": len(feasible),
        "feasible_share": len(feasible) / len(rows) if rows else 0.0,
        "unconfirmed": len(unconfirmed), "wrong_exit_status": len(wrong_exit),
        "ratio_median": statistics.median(ratios) if ratios else None,
        "ratio_max": max(ratios) if ratios else None,
        "feasible_ratio_median": statistics.median(feasible_ratios) if feasible_ratios else None,
        "feasible_ratio_max": max(feasible_ratios) if feasible_ratios else None,
    }

    lines = ["| scenario | feasible (of %d) | confirmed | time ratio median | time ratio max | best cost |" % (3 * seeds),
             "|---|---|---|---|---|---|"]
    for name in sorted({r["scenario"] for r in rows}):
        mine = [r for r in done if r["scenario"] == name]
        f = [r for r in mine if r["feasible"]]
        rs = [r["ratio"] for r in f]
        lines.append("| %s | %d | %d | %s | %s | %s |" % (
            name, len(f), sum(1 for r in f if r["confirmed"]),
            "%.4f" % statistics.median(rs) if rs else "-", "%.4f" % max(rs) if rs else "-",
            "%.4f" % min(r["cost"] for r in f) if f else "-"))
    lines.append("| **all %d runs** | **%d (%.1f%%)** | **%d** | **%.4f** | **%.4f** | |" % (
        len(rows), len(feasible), 100.0 * summary["feasible_share"],
        len(feasible) - len(unconfirmed), summary["feasible_ratio_median"] or 0,
        summary["feasible_ratio_max"] or 0))
    table = "\n".join(lines) + "\n"
    if table_file:
        with open(table_file, "w") as f:
            f.write(table)
    print(table)
    for r in errors:
        print("ERROR %s %s seed %d: %s" % (r["scenario"], r["algorithm"], r["seed"], r["error"]))
    for r in unconfirmed:
        print("UNCONFIRMED %s %s seed %d: %s" % (r["scenario"], r["algorithm"], r["seed"], r["failures"]))
    for r in wrong_exit:
        print("WRONG EXIT %s %s seed %d: exit %d, feasible %s" % (r["scenario"], r["algorithm"], r["seed"],
              r["exit"], r["feasible"]))
    for r in done:
        if not r["feasible"]:
            print("infeasible %s %s seed %d: %s" % (r["scenario"], r["algorithm"], r["seed"],
                  (r["reasons"] or ["?"])[0]))
    print(json.dumps(summary))
    ok = (not errors and not unconfirmed and not wrong_exit and summary["feasible_share"] >= 0.95
          and summary["feasible_ratio_median"] is not None
          and summary["feasible_ratio_median"] <= 1.03 and summary["feasible_ratio_max"] <= 1.10)
    print("suite: %s" % ("PASSED" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
