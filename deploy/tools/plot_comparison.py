#!/usr/bin/python3
"""Compares the algorithms' results on one scenario. SCENARIO_DIR holds one result directory per
algorithm (e.g. out/two_obstacles/{ga,pso,sa}/, each written by `trajswarm plan --out`); this
writes into SCENARIO_DIR: convergence.png (every algorithm on one chart, against iteration and
against evaluations), path_3d.png (the tool paths overlaid with the obstacles), path_xy.png (the
same in projection), seeds.png (median and spread over the seeds of each algorithm, when
SCENARIO_DIR holds several result directories per algorithm) and comparison.md (the table of final
figures and the spread over seeds). See docs/plots.md.

Usage: plot_comparison.py SCENARIO_DIR [--scenario FILE] [--out DIR]
Exit codes: 0 on success, 2 on a missing or malformed input (message on stderr).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

import trajswarm_plot as lib  # noqa: E402
from trajswarm_plot import plt  # noqa: E402

ALGORITHM_ORDER = ["ga", "pso", "sa"]
VIEWS_3D = [("perspective", 25, -50), ("seen from the front (+x)", 6, 2)]
PROJECTIONS = [("top view", (0, 1)), ("front view (from +x)", (1, 2))]


class Run:
    """One algorithm's result directory, read once."""

    def __init__(self, result_dir):
        self.dir = result_dir
        self.result = lib.read_result(result_dir)
        self.trajectory = lib.read_trajectory(result_dir)
        self.history = lib.read_history(result_dir)
        self.summary = lib.summarise(self.result, result_dir, self.trajectory)
        self.name = self.summary["algorithm"]


def find_runs(scenario_dir):
    if not os.path.isdir(scenario_dir):
        raise lib.PlotInputError(f"'{scenario_dir}' is not a directory")
    # DIR/RUN/result.json, or DIR/ALGORITHM/seedN/result.json as deploy/make_results.sh writes.
    dirs = []
    for d in sorted(os.listdir(scenario_dir)):
        folder = os.path.join(scenario_dir, d)
        if os.path.isfile(os.path.join(folder, lib.RESULT_FILE)):
            dirs.append(folder)
        elif os.path.isdir(folder):
            dirs += [os.path.join(folder, s) for s in sorted(os.listdir(folder))
                     if os.path.isfile(os.path.join(folder, s, lib.RESULT_FILE))]
    if not dirs:
        raise lib.PlotInputError(f"'{scenario_dir}' holds no result directory (no */"
                                 f"{lib.RESULT_FILE} or */*/{lib.RESULT_FILE})")
    for d in dirs:
        lib.check_result_dir(d)
    runs = [Run(d) for d in dirs]
    runs.sort(key=lambda r: (ALGORITHM_ORDER.index(r.name) if r.name in ALGORITHM_ORDER
                             else len(ALGORITHM_ORDER), r.name, r.dir))
    return runs


def labels_of(runs):
    """Legend labels: the algorithm, with the folder name when two runs share an algorithm."""
    names = [r.name for r in runs]
    return [r.name if names.count(r.name) == 1 else f"{r.name} ({os.path.basename(r.dir)})"
            for r in runs]


def plot_convergence(runs, title, path):
    figure, axes = plt.subplots(1, 2, figsize=(15, 5.8))
    labels = labels_of(runs)
    series = []
    for k, (run, label) in enumerate(zip(runs, labels)):
        colour = lib.algorithm_colour(run.name, k)
        history = run.history
        mean = history.get("mean_cost")
        series += [history["best_cost"], mean]
        for ax, x_key in zip(axes, ("iteration", "evaluations")):
            ax.plot(history[x_key], history["best_cost"], color=colour, linewidth=2,
                    label=f"{label}: best")
            if mean is not None and np.isfinite(mean).any():
                ax.plot(history[x_key], mean, color=colour, linewidth=1.1, linestyle="--",
                        alpha=0.8, label=f"{label}: {lib.mean_cost_label(run.name)}")
    log = lib.use_log_scale(*series)
    for ax, x_label in zip(axes, ("iteration", "evaluations")):
        if log:
            ax.set_yscale("log")
        ax.set_xlabel(x_label)
        ax.set_ylabel("cost (cost units)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title("against iteration (batch sizes differ between algorithms)")
    axes[1].set_title("against evaluations (same budget axis)")
    style = [Line2D([], [], color="black", linewidth=2, label="best so far (solid)"),
             Line2D([], [], color="black", linewidth=1.1, linestyle="--",
                    label="mean of the iteration's population / swarm / SA neighbours (dashed)")]
    colours = [Line2D([], [], color=lib.algorithm_colour(r.name, k), linewidth=3,
                      label=f"{label}: final best {r.history['best_cost'][-1]:.4g}")
               for k, (r, label) in enumerate(zip(runs, labels))]
    figure.legend(handles=colours + style, loc="lower center", ncol=min(len(colours) + 2, 4), fontsize=9)
    figure.suptitle(f"Convergence - {title}")
    legend_rows = (len(colours) + 2 + 3) // 4
    figure.subplots_adjust(bottom=0.12 + 0.05 * legend_rows, top=0.86, wspace=0.2)
    return lib.save(figure, path)


def by_algorithm(runs):
    """[(algorithm, [runs of it])] in ALGORITHM_ORDER, then by name."""
    groups = {}
    for run in runs:
        groups.setdefault(run.name, []).append(run)
    return list(groups.items())  # runs are already sorted by algorithm


def best_on_grid(run, grid):
    """The run's best-so-far cost at each evaluation count of grid (a step function: the best
    after the last iteration whose count is <= it; NaN before the first iteration)."""
    evaluations, best = run.history["evaluations"], run.history["best_cost"]
    index = np.searchsorted(evaluations, grid, side="right") - 1
    values = np.where(index >= 0, best[np.clip(index, 0, None)], np.nan)
    return values


def seed_spread(runs):
    """{algorithm: dict(seeds, costs, median, low, high, feasible)} over the runs of each."""
    spread = {}
    for name, group in by_algorithm(runs):
        costs = np.array([r.summary["cost"] if r.summary["cost"] is not None else np.nan
                          for r in group])
        finite = costs[np.isfinite(costs)]
        spread[name] = dict(
            seeds=[r.summary["seed"] for r in group], costs=costs,
            median=float(np.median(finite)) if finite.size else None,
            low=float(finite.min()) if finite.size else None,
            high=float(finite.max()) if finite.size else None,
            feasible=sum(1 for r in group if r.summary["feasible"] is True))
    return spread


def plot_seeds(runs, title, path):
    """Per algorithm over its seeds: the median best-so-far against evaluations with the band
    between the best and the worst seed, and every seed's final cost with the median."""
    groups = by_algorithm(runs)
    spread = seed_spread(runs)
    figure, (left, right) = plt.subplots(1, 2, figsize=(15, 5.8),
                                         gridspec_kw={"width_ratios": [2, 1]})
    series = []
    for k, (name, group) in enumerate(groups):
        colour = lib.algorithm_colour(name, k)
        top = max(r.history["evaluations"][-1] for r in group)
        grid = np.unique(np.concatenate([r.history["evaluations"] for r in group]))
        grid = grid[grid <= top]
        curves = np.array([best_on_grid(r, grid) for r in group])
        with np.errstate(all="ignore"):
            median = np.nanmedian(curves, axis=0)
            low, high = np.nanmin(curves, axis=0), np.nanmax(curves, axis=0)
        series += [low, high]
        left.plot(grid, median, color=colour, linewidth=2, drawstyle="steps-post",
                  label=f"{name}: median of {len(group)} seed(s)")
        left.fill_between(grid, low, high, color=colour, alpha=0.2, step="post",
                          label=f"{name}: best to worst seed")
        s = spread[name]
        x = np.full(len(s["costs"]), k, dtype=float) + np.linspace(-0.12, 0.12, len(s["costs"]))
        right.scatter(x, s["costs"], color=colour, edgecolor="black", zorder=5,
                      label=f"{name}: seeds {', '.join(str(v) for v in s['seeds'])}")
        if s["median"] is not None:
            right.plot([k - 0.25, k + 0.25], [s["median"]] * 2, color="black", linewidth=2)
            right.annotate(f"median {s['median']:.4g}\n[{s['low']:.4g}, {s['high']:.4g}]",
                           (k + 0.27, s["median"]), fontsize=8, va="center")
    if lib.use_log_scale(*series):
        left.set_yscale("log")
    left.set_xlabel("evaluations")
    left.set_ylabel("best cost so far (cost units)")
    left.set_title("best so far against evaluations: median and spread over seeds")
    left.grid(True, which="both", alpha=0.3)
    left.legend(fontsize=8)
    right.set_xticks(range(len(groups)))
    right.set_xticklabels([name for name, _ in groups])
    right.set_xlim(-0.5, len(groups) - 0.2)
    right.set_ylabel("final cost (cost units)")
    right.set_title("final cost per seed (bar: median)")
    right.grid(True, axis="y", alpha=0.3)
    right.legend(fontsize=8, loc="best")  # where it hides no seed's point
    figure.suptitle(f"Seeds - {title}")
    figure.tight_layout(rect=(0, 0, 1, 0.95))
    return lib.save(figure, path)


def plot_paths_3d(runs, scenario, poses, title, path):
    obstacles = scenario.obstacles if scenario else []
    points = lib.scene_points([r.trajectory for r in runs], obstacles, poses)
    labels = labels_of(runs)
    figure = plt.figure(figsize=(15, 6.5))
    for k, (view, elevation, azimuth) in enumerate(VIEWS_3D):
        ax = figure.add_subplot(1, len(VIEWS_3D), k + 1, projection="3d")
        lib.draw_obstacles_3d(ax, obstacles)
        for i, (run, label) in enumerate(zip(runs, labels)):
            xyz = lib.path_points(run.trajectory)
            ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color=lib.algorithm_colour(run.name, i),
                    linewidth=2.2, zorder=5, label=f"{label} tool path")
        lib.draw_poses_3d(ax, poses)
        lib.set_equal_aspect_3d(ax, points)
        lib.set_view_3d(ax, view, elevation, azimuth)
        if k == 0:
            handles, legend_labels = ax.get_legend_handles_labels()
    figure.legend(handles, legend_labels, loc="lower center", ncol=3, fontsize=8)
    figure.suptitle(f"Tool paths with obstacles - {title}")
    figure.subplots_adjust(left=0.0, right=0.97, bottom=0.1, top=0.97, wspace=0.0)
    return lib.save(figure, path)


def plot_paths_projections(runs, scenario, poses, title, path):
    labels = labels_of(runs)

    def draw_paths(ax, i, j):
        for n, (run, label) in enumerate(zip(runs, labels)):
            xyz = lib.path_points(run.trajectory)
            ax.plot(xyz[:, i], xyz[:, j], color=lib.algorithm_colour(run.name, n), linewidth=2,
                    label=f"{label} tool path")

    return lib.plot_projections(path, f"Tool paths, projections - {title}", PROJECTIONS,
                                (13, 5.8), scenario.obstacles if scenario else [], poses,
                                draw_paths)


def comparison_markdown(runs, scenario_label):
    labels = labels_of(runs)
    header = ["algorithm"] + [title for _, title, _ in lib.SUMMARY_FIELDS]
    lines = [f"# Comparison on scenario `{scenario_label}`", ""]
    seeds = sorted({str(r.summary["seed"]) for r in runs})
    lines.append(f"Results: {', '.join(f'`{os.path.basename(r.dir)}`' for r in runs)}; "
                 f"seed(s): {', '.join(seeds)}.")
    lines.append("")
    lines.append("| " + " | ".join(header) + " |")
    lines.append("|" + "|".join([" --- "] + [" ---: "] * (len(header) - 1)) + "|")
    for run, label in zip(runs, labels):
        cells = [label] + [lib.format_number(run.summary[key]) for key, _, _ in lib.SUMMARY_FIELDS]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "## Spread over seeds", "",
              "| algorithm | seeds | feasible | median final cost | best | worst |",
              "| --- | --- | ---: | ---: | ---: | ---: |"]
    for name, s in seed_spread(runs).items():
        lines.append(f"| {name} | {', '.join(str(v) for v in s['seeds'])} | "
                     f"{s['feasible']} of {len(s['seeds'])} | {lib.format_number(s['median'])} | "
                     f"{lib.format_number(s['low'])} | {lib.format_number(s['high'])} |")
    lines += ["",
              "Final cost: the scenario's cost of the best path (docs/cost.md). Execution time: "
              "the minimum time at the optimisation's samples (the cost's criterion), and the "
              "duration of trajectory.csv (dense samples, slowed until every row is within the "
              "limits). Min manipulability: at the optimisation's samples. Min clearance: over "
              "the optimisation's samples (the cost's closed-form distances) and over the dense "
              "FCL re-check (certified); n/a without obstacles. Evaluations to first feasible: "
              "evaluations up to and including the first feasible candidate, in candidate order. "
              "Wall time: the optimisation loop.", ""]
    return "\n".join(lines)


def plot_comparison(scenario_dir, scenario_file=None, out_dir=None):
    runs = find_runs(scenario_dir)
    out_dir = out_dir or scenario_dir
    os.makedirs(out_dir, exist_ok=True)
    scenario_path = None
    for run in runs:  # --scenario first, else the first result that names an existing file
        scenario_path = lib.scenario_path_of(run.result, run.dir, scenario_file)
        if scenario_path:
            break
    scenario = lib.ScenarioInfo(scenario_path) if scenario_path else None
    if scenario is None:
        print(f"plot_comparison: warning: no scenario file for '{scenario_dir}' (give "
              "--scenario): plots without obstacles and imposed poses", file=sys.stderr)
    names = sorted({r.summary["scenario"] for r in runs})
    if len(names) > 1:
        print(f"plot_comparison: warning: the results are of different scenarios: "
              f"{', '.join(names)}", file=sys.stderr)
    scenario_label = names[0] if names != ["?"] else (scenario.name if scenario else "?")
    title = f"{scenario_label}: " + ", ".join(labels_of(runs))
    poses = lib.imposed_poses(scenario, runs[0].trajectory)

    convergence = plot_convergence(runs, title, os.path.join(out_dir, "convergence.png"))
    path_3d = plot_paths_3d(runs, scenario, poses, title, os.path.join(out_dir, "path_3d.png"))
    path_xy = plot_paths_projections(runs, scenario, poses, title,
                                     os.path.join(out_dir, "path_xy.png"))
    seeds = plot_seeds(runs, title, os.path.join(out_dir, "seeds.png"))
    table = os.path.join(out_dir, "comparison.md")
    with open(table, "w") as handle:
        handle.write(comparison_markdown(runs, scenario_label))
    return [convergence, path_3d, path_xy, seeds, table]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario_dir", help="folder holding one result directory per algorithm")
    parser.add_argument("--scenario", help="scenario YAML (default: the path in result.json)")
    parser.add_argument("--out", help="folder for the outputs (default: SCENARIO_DIR)")
    args = parser.parse_args(argv)
    return lib.print_outputs("plot_comparison",
                             lambda: plot_comparison(args.scenario_dir, args.scenario, args.out))


if __name__ == "__main__":
    sys.exit(main())
