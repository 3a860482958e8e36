#!/usr/bin/python3
"""Throughput of the distributed planner against the in-process runner, in one run.

    /usr/bin/python3 tests/bench/bench_distributed.py --cli build/services/trajswarm \
        [--repeats 5] [--evaluations 64000] [--populations 64,256] [--domain 230] [--out FILE]
        [--secure] [--executors 1,2]

For each population P, plans `two_obstacles` with PSO (swarm_size = P, so every iteration is one
batch of exactly P candidates) and the same seed in five set-ups:
  in-process with 1 and 2 threads, and over DDS (coordinator + 1 or 2 single-thread workers,
  each worker on a CPU of its own with `--cpus` and the coordinator on the last CPU, as
  docs/deploy.md recommends; and 2 workers again with no `--cpus`, where the kernel places them).
With --executors 2 only the 2-thread and 2-worker set-ups run (issue 18's line, in about half
the time). The set-ups are interleaved within each repetition, each DDS set-up right after the
in-process one with as many executors, so that machine noise hits them alike; every figure is the
median over the repetitions. Ratios are given two ways: the ratio of the medians, and the median of the
per-repetition ratios (each DDS run against the in-process run of the same repetition, seconds
apart), which a slow phase of the machine spanning a few runs moves less.

Per run it reads result.json: evaluations, iterations, wall_seconds (in-process: the runner's
wall time; DDS: the coordinator's, from accepting the request to the last tell) and
evaluation_seconds (time spent inside the cost, summed over threads or workers). From them:
  throughput = evaluations / wall_seconds
  overhead per iteration = (wall_seconds - evaluation_seconds / executors) / iterations
i.e. the wall time in which an executor was not evaluating: scheduling, transport, the
optimiser's own work, publishing progress and best trajectories, waiting for the slowest batch.
DDS runs include the request's start-up (workers receiving the problem and building their cost
model); the "steady" column removes it by differencing a run with half the budget.

All DDS traffic uses the loopback-only profile (deploy/dds/loopback.xml) on --domain.
With --secure a sixth set-up follows "DDS, 2 workers" in every repetition: the same, pinned, on
the secure loopback profiles (DDS Security: authentication, access control, AES-GCM on every
submessage and payload; deploy/dds/security/make_security.sh demo, certificates in the
benchmark's temporary directory), and the table says what security costs against the plain
profile, run by run.
"""
import argparse
import json
import os
import pathlib
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

SCENARIO = "two_obstacles"
ALGORITHM = "pso"
SEED = 11


def run_plan(cli, deploy, out_dir, population, evaluations, extra):
    """Runs one `trajswarm plan` and returns its result.json as a dict."""
    if out_dir.exists():
        shutil.rmtree(out_dir)
    command = [cli, "plan", "--scenario", str(deploy / "scenarios" / f"{SCENARIO}.yaml"),
               "--algorithm", ALGORITHM, "--seed", str(SEED), "--max-evaluations",
               str(evaluations), "--param", f"swarm_size={population}", "--out", str(out_dir)]
    done = subprocess.run(command + extra, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, timeout=600)
    if done.returncode != 0:
        sys.exit(f"bench_distributed: {' '.join(command + extra)} failed:\n{done.stdout[-3000:]}")
    with open(out_dir / "result.json") as f:
        return json.load(f)


class Cluster:
    """A coordinator and `workers` single-thread workers on one domain, stopped by PID."""

    def __init__(self, cli, profiles, domain, workers, work_dir, pinned):
        self.processes = []
        self.log = work_dir / f"cluster_{workers}.log"
        log = open(self.log, "w")
        common = ["--domain", str(domain)]
        cpus = sorted(os.sched_getaffinity(0))
        pin = (lambda cpu: ["--cpus", str(cpu)]) if pinned else (lambda cpu: [])
        self.processes.append(subprocess.Popen(
            [cli, "coordinator", "--state-dir", str(work_dir / f"state_{workers}"), "--profile",
             str(profiles["coordinator"])] + common + pin(cpus[-1]),
            stdout=log, stderr=subprocess.STDOUT))
        for i in range(workers):
            self.processes.append(subprocess.Popen(
                [cli, "worker", "--threads", "1", "--name", f"bench-w{i}", "--profile",
                 str(profiles["worker"])] + common + pin(cpus[i % len(cpus)]),
                stdout=log, stderr=subprocess.STDOUT))
        # The coordinator's clock starts when it accepts a request: submit only once it has
        # registered every worker, or the wait for them would count as its wall time.
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if self.log.read_text().count("joined (") >= workers:
                return
            if any(p.poll() is not None for p in self.processes):
                break
            time.sleep(0.1)
        self.stop()
        sys.exit(f"bench_distributed: the workers did not join; see {self.log}:\n"
                 + self.log.read_text()[-3000:])

    def stop(self):
        for p in self.processes:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in self.processes:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        self.processes = []


def figures(result, executors):
    wall = result["wall_seconds"]
    busy = result["evaluation_seconds"] / executors
    return {"evaluations": result["evaluations"], "iterations": result["iterations"],
            "wall": wall, "throughput": result["evaluations"] / wall,
            "idle": wall - busy, "cost": result["cost"]["total"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", required=True, help="the trajswarm binary")
    parser.add_argument("--deploy", default=str(pathlib.Path(__file__).resolve().parents[2]
                                                / "deploy"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--evaluations", type=int, default=64000)
    parser.add_argument("--populations", default="64,256")
    parser.add_argument("--domain", type=int, default=230)
    parser.add_argument("--out", help="write the markdown table here (default: stdout)")
    parser.add_argument("--secure", action="store_true",
                        help="also run 2 workers on the secure loopback profiles (DDS Security)")
    parser.add_argument("--executors", default="1,2",
                        help="executor counts to run (default 1,2): 2 runs only the 2-thread "
                             "and 2-worker set-ups, the issue-18 line")
    args = parser.parse_args()
    cli = os.path.abspath(args.cli)
    deploy = pathlib.Path(args.deploy)
    profile = deploy / "dds" / "loopback.xml"
    populations = [int(p) for p in args.populations.split(",")]
    if args.repeats < 1 or args.evaluations < 2 * max(populations):
        sys.exit("bench_distributed: need --repeats >= 1 and --evaluations >= 2 x population")
    setups = [("in-process", 1), ("dds", 1), ("in-process", 2), ("dds", 2), ("dds-unpinned", 2)]
    if args.secure:
        setups.insert(4, ("dds-secure", 2))
    executor_counts = {int(e) for e in args.executors.split(",")}
    if not executor_counts or not executor_counts <= {1, 2}:
        sys.exit("bench_distributed: --executors takes 1, 2 or 1,2")
    if args.secure and 2 not in executor_counts:
        sys.exit("bench_distributed: --secure runs 2 workers: keep 2 in --executors")
    setups = [s for s in setups if s[1] in executor_counts]
    samples = {}  # (setup, executors, population, budget) -> list of figures
    budgets = (args.evaluations, args.evaluations // 2)

    work = pathlib.Path(tempfile.mkdtemp(prefix="bench_distributed_"))
    plain = {role: profile for role in ("coordinator", "worker", "client")}
    secure = {role: work / "security" / role / "loopback.xml"
              for role in ("coordinator", "worker", "client")}
    cluster = None
    try:
        if args.secure:
            subprocess.run(["bash", str(deploy / "dds" / "security" / "make_security.sh"), "demo",
                            str(work / "security")], check=True, stderr=subprocess.DEVNULL)
        for repeat in range(args.repeats):
            for kind, executors in setups:
                profiles = secure if kind == "dds-secure" else plain
                if kind != "in-process":
                    cluster = Cluster(cli, profiles, args.domain, executors, work,
                                      pinned=kind != "dds-unpinned")
                for population in populations:
                    for budget in budgets:
                        if kind == "in-process":
                            extra = ["--in-process", "--threads", str(executors)]
                        else:
                            extra = ["--domain", str(args.domain), "--profile",
                                     str(profiles["client"]), "--timeout", "300"]
                        result = run_plan(cli, deploy, work / "run", population, budget, extra)
                        f = figures(result, executors)
                        samples.setdefault((kind, executors, population, budget), []).append(f)
                        print(f"repeat {repeat + 1}/{args.repeats} {kind} x{executors} "
                              f"P={population} {budget} evaluations: "
                              f"{f['throughput']:.0f} evaluations/s, "
                              f"{1e3 * f['idle'] / f['iterations']:.3f} ms/iteration idle",
                              file=sys.stderr, flush=True)
                if cluster:
                    cluster.stop()
                    cluster = None
    finally:
        if cluster:
            cluster.stop()
        subprocess.run(["fastdds", "shm", "clean"], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        shutil.rmtree(work, ignore_errors=True)

    def median(key, setup, executors, population, budget):
        return statistics.median(s[key] for s in samples[(setup, executors, population, budget)])

    def paired_ratio(setup, executors, population, budget):
        """Median over the repetitions of this set-up's throughput / the in-process one's."""
        runs = samples[(setup, executors, population, budget)]
        references = samples[("in-process", executors, population, budget)]
        return statistics.median(r["throughput"] / q["throughput"]
                                 for r, q in zip(runs, references))

    full, half = budgets
    lines = [f"Scenario `{SCENARIO}`, {ALGORITHM} (swarm_size = population, one batch per "
             f"iteration), seed {SEED}, {full} evaluations, medians of {args.repeats} "
             f"repetitions; DDS: coordinator defaults (automatic batch size), single-thread workers, "
             f"each on its own CPU and the coordinator on the last one (`--cpus`) unless "
             f"unpinned.", "",
             "| population | set-up | evaluations/s | vs in-process, same executors "
             "| median of per-repetition ratios | idle ms/iteration | steady idle ms/iteration "
             "| final cost |",
             "|---|---|---|---|---|---|---|---|"]
    for population in populations:
        for kind, executors in setups:
            key = (kind, executors, population)
            throughput = median("throughput", *key, full)
            reference = median("throughput", "in-process", executors, population, full)
            iterations = samples[key + (full,)][0]["iterations"]
            idle = median("idle", *key, full) / iterations
            # The same run with half the budget has the same start-up: the difference is the
            # idle time of the extra iterations alone.
            half_iterations = samples[key + (half,)][0]["iterations"]
            steady = ((median("idle", *key, full) - median("idle", *key, half))
                      / (iterations - half_iterations))
            costs = {s["cost"] for s in samples[key + (full,)]}
            cost = "%.6f" % costs.pop() if len(costs) == 1 else "varies!"
            label = (f"in-process, {executors} thread{'s' if executors > 1 else ''}"
                     if kind == "in-process"
                     else f"DDS, {executors} worker{'s' if executors > 1 else ''}"
                     + {"dds-unpinned": ", unpinned", "dds-secure": ", secure profile"}.get(kind, ""))
            ratio = "1 (reference)" if kind == "in-process" else f"{throughput / reference:.3f}"
            paired = ("" if kind == "in-process"
                      else f"{paired_ratio(kind, executors, population, full):.3f}")
            lines.append(f"| {population} | {label} | {throughput:.0f} | {ratio} | {paired} | "
                         f"{1e3 * idle:.3f} | {1e3 * steady:.3f} | {cost} |")
    for population in populations if 2 in executor_counts else []:
        two_threads = median("throughput", "in-process", 2, population, full)
        lines.append("")
        for kind, how in (("dds", "with --cpus"), ("dds-unpinned", "unpinned")):
            two_workers = median("throughput", kind, 2, population, full)
            lines.append(f"Population {population}: 2 workers ({how}) reach "
                         f"{100 * two_workers / two_threads:.1f}% of the 2-thread in-process "
                         f"throughput (median of per-repetition ratios: "
                         f"{100 * paired_ratio(kind, 2, population, full):.1f}%; "
                         f"target >= 90%).")
    if args.secure:
        lines.append("")
        for population in populations:
            plain_runs = samples[("dds", 2, population, full)]
            secure_runs = samples[("dds-secure", 2, population, full)]
            ratios = [s["throughput"] / p["throughput"] for s, p in zip(secure_runs, plain_runs)]
            lines.append(f"Population {population}: 2 workers on the secure profile reach "
                         f"{100 * median('throughput', 'dds-secure', 2, population, full) / median('throughput', 'dds', 2, population, full):.1f}% "
                         f"of the plain profile's throughput (median of per-repetition ratios "
                         f"{100 * statistics.median(ratios):.1f}%, from {100 * min(ratios):.1f}% "
                         f"to {100 * max(ratios):.1f}%).")
    # The machine's own noise in this run: the same in-process plan (1 thread, or 2 with
    # --executors 2), repetition by repetition (its spread bounds how far any ratio above can be
    # trusted).
    lines.append("")
    fewest = min(executor_counts)
    for population in populations:
        reference = [s["throughput"] for s in samples[("in-process", fewest, population, full)]]
        lines.append(f"Machine noise, population {population}: in-process {fewest} "
                     f"thread{'s' if fewest > 1 else ''} from "
                     f"{min(reference):.0f} to {max(reference):.0f} evaluations/s over the "
                     f"repetitions ({100 * (max(reference) / min(reference) - 1):.0f}% spread).")
    text = "\n".join(lines) + "\n"
    if args.out:
        pathlib.Path(args.out).write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
