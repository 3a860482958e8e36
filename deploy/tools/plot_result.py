#!/usr/bin/python3
"""Draws the plots of one trajswarm result directory (trajectory.csv, history.csv, result.json)
as PNG files in that directory: path_3d.png, path_xy.png, quaternions.png, joints.png,
velocities.png, accelerations.png, convergence.png. See docs/plots.md.

Usage: plot_result.py RESULT_DIR [--scenario FILE] [--out DIR]
Exit codes: 0 on success, 2 on a missing or malformed input (message on stderr).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import FormatStrFormatter  # noqa: E402

import trajswarm_plotlib as lib  # noqa: E402
from trajswarm_plotlib import plt  # noqa: E402

VIEWS_3D = [("perspective", 25, -50), ("seen from the front (+x)", 6, 2)]
PROJECTIONS = [("top view", (0, 1)), ("front view (from +x)", (1, 2)), ("side view", (0, 2))]
AXIS_NAMES = ("x", "y", "z")


def run_title(summary):
    feasible = {True: "feasible", False: "INFEASIBLE"}.get(summary["feasible"], "feasibility ?")
    seed = "" if summary["seed"] is None else f", seed {summary['seed']}"
    cost = "" if summary["cost"] is None else f", cost {summary['cost']:.4g}"
    return f"{summary['scenario']}: {summary['algorithm']}{seed}{cost}, {feasible}"


def mark_pose_times(ax, pose_times):
    """Dotted vertical lines where the tool passes the imposed poses, named on a top axis."""
    for _, t, _ in pose_times:
        ax.axvline(t, color="grey", linestyle=":", linewidth=1.0)
    if pose_times:
        top = ax.secondary_xaxis("top")
        top.set_xticks([t for _, t, _ in pose_times])
        top.set_xticklabels([pose.label for pose, _, _ in pose_times], fontsize=7, color="grey")
        top.tick_params(length=2, pad=1)


def control_polygon(result):
    """The NURBS control points of result.json as (n, 3), or None."""
    points = lib.lookup(result, "nurbs.control_points")
    try:
        polygon = np.array(points, dtype=float).reshape(-1, 3)
    except (TypeError, ValueError):
        return None
    return polygon if len(polygon) >= 2 and np.isfinite(polygon).all() else None


def plot_path_3d(trajectory, scenario, poses, polygon, title, path):
    obstacles = scenario.obstacles if scenario else []
    points = lib.scene_points([trajectory], obstacles, poses)
    if polygon is not None:
        points = np.vstack([points, polygon])
    figure = plt.figure(figsize=(15, 6.5))
    for k, (view, elevation, azimuth) in enumerate(VIEWS_3D):
        ax = figure.add_subplot(1, len(VIEWS_3D), k + 1, projection="3d")
        lib.draw_obstacles_3d(ax, obstacles)
        xyz = lib.path_points(trajectory)
        ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color="#1f77b4", linewidth=2.2, zorder=5,
                label="tool path")
        # The path's shadow on the floor helps judge where it passes relative to the obstacles.
        ax.plot(xyz[:, 0], xyz[:, 1], np.zeros(len(xyz)), color="#1f77b4", linewidth=0.8,
                linestyle=":", alpha=0.7, label="tool path on the floor (z = 0)")
        if polygon is not None:
            ax.plot(polygon[:, 0], polygon[:, 1], polygon[:, 2], color="grey", linewidth=0.8,
                    linestyle="--", marker="x", markersize=4, alpha=0.7,
                    label="NURBS control polygon")
        lib.draw_poses_3d(ax, poses)
        lib.set_equal_aspect_3d(ax, points)
        lib.set_view_3d(ax, view, elevation, azimuth)
        if k == 0:
            handles, labels = ax.get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=True)
    figure.suptitle(f"Tool path with obstacles - {title}")
    figure.subplots_adjust(left=0.0, right=0.97, bottom=0.1, top=0.97, wspace=0.0)
    return lib.save(figure, path)


def plot_path_projections(trajectory, scenario, poses, title, path):
    obstacles = scenario.obstacles if scenario else []
    xyz = lib.path_points(trajectory)
    figure, axes = plt.subplots(1, len(PROJECTIONS), figsize=(16, 5.5))
    for k, (ax, (view, (i, j))) in enumerate(zip(axes, PROJECTIONS)):
        lib.draw_obstacles_2d(ax, obstacles, (i, j), with_labels=(k == 0))
        ax.plot(xyz[:, i], xyz[:, j], color="#1f77b4", linewidth=2, label="tool path")
        lib.draw_poses_2d(ax, poses, (i, j), with_labels=(k == 0))
        if i == 0 and j == 1:
            ax.scatter([0], [0], marker="^", color="black", s=60, label="robot base")
        if j == 2:
            ax.axhline(0, color="black", linewidth=0.8)  # the floor
        ax.set_xlabel(f"{AXIS_NAMES[i]} (m)")
        ax.set_ylabel(f"{AXIS_NAMES[j]} (m)")
        ax.set_title(view)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    figure.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8)
    figure.suptitle(f"Tool path, projections - {title}")
    figure.subplots_adjust(bottom=0.22, top=0.88, wspace=0.25)
    return lib.save(figure, path)


def continuous_quaternions(trajectory):
    """(n, 4) [w, x, y, z] rows with each sign chosen to continue the previous row's (q and -q are
    one rotation). trajectory.csv is written that way already; older files kept w >= 0, whose
    components jump between +1 and -1 when the tool points down (w near 0)."""
    q = np.column_stack([trajectory[c] for c in ("qw", "qx", "qy", "qz")]).copy()
    flips = 0
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
            flips += 1
    return q, flips


def plot_quaternions(trajectory, poses, pose_times, title, path):
    t = trajectory["t"]
    q, flips = continuous_quaternions(trajectory)
    figure, ax = plt.subplots(figsize=(10, 5))
    colours = {"qw": "black", "qx": "#1f77b4", "qy": "#ff7f0e", "qz": "#2ca02c"}
    # Distinct dashes, so that components lying on each other (often 0) stay visible.
    dashes = {"qw": "-", "qx": "-", "qy": "--", "qz": "-."}
    for k, (name, colour) in enumerate(colours.items()):
        ax.plot(t, q[:, k], color=colour, linestyle=dashes[name], linewidth=1.6, label=name)
    # The imposed orientations, sign-aligned with the plotted quaternion at that time.
    for pose, time, row in pose_times:
        if pose.orientation is None:
            continue
        imposed = pose.orientation if np.dot(pose.orientation, q[row]) >= 0 else -pose.orientation
        for value, colour in zip(imposed, colours.values()):
            ax.scatter([time], [value], marker="o", facecolor="none", edgecolor=colour, s=70,
                       zorder=5)
    ax.scatter([], [], marker="o", facecolor="none", edgecolor="grey", s=70,
               label="imposed orientation")
    mark_pose_times(ax, pose_times)
    if flips:
        ax.text(0.01, 0.02, f"sign of {flips} row(s) flipped for continuity (q and -q are the "
                "same rotation)", transform=ax.transAxes, fontsize=8, color="grey")
    ax.set_ylim(-1.1, 1.1)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("quaternion component (unitless)")
    ax.set_title(f"Tool orientation quaternion [w, x, y, z] - {title}", pad=14)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return lib.save(figure, path)


def limit_in_view(limit, data_lo, data_hi):
    """Whether a position limit is close enough to the data to be drawn without flattening it."""
    span = max(data_hi - data_lo, 0.5)
    return np.isfinite(limit) and data_lo - span <= limit <= data_hi + span


def draw_limit_gauge(ax, values, lower, upper):
    """A narrow bar beside the subplot: the joint's whole limit range, its limits as dashed red
    lines, and the interval the motion uses (blue), for limits too far to share the main axis."""
    gauge = ax.inset_axes([1.03, 0.0, 0.04, 1.0])
    gauge.axhspan(lower, upper, color="#eeeeee")
    gauge.axhspan(values.min(), values.max(), color="#1f77b4", alpha=0.8)
    gauge.axhline(lower, **lib.LIMIT_STYLE)
    gauge.axhline(upper, **lib.LIMIT_STYLE)
    margin = 0.04 * (upper - lower)
    gauge.set_ylim(lower - margin, upper + margin)
    gauge.set_xticks([])
    gauge.yaxis.tick_right()
    gauge.set_yticks([lower, 0.0, upper] if lower < 0 < upper else [lower, upper])
    gauge.yaxis.set_major_formatter(FormatStrFormatter("%.2f"))
    gauge.tick_params(axis="y", labelsize=7)


def plot_joint_quantity(trajectory, limits, pose_times, prefix, quantity, unit, title, path):
    """2 x 3 subplots of one joint quantity against time with its limits (dashed red).

    Velocity and acceleration plots always span +-limit (the share of the limit used is the
    point). Position limits are often far from the motion (q4: +-6.1 rad): a limit is drawn when
    it lies within one data span of the curve, else the subplot's title gives it."""
    t = trajectory["t"]
    figure, axes = plt.subplots(2, 3, figsize=(16, 7.5), sharex=True)
    gauges = False
    for j, ax in enumerate(axes.flat):
        values = trajectory[f"{prefix}{j + 1}"]
        ax.plot(t, values, color="#1f77b4", linewidth=1.5, label=quantity)
        ax.yaxis.get_major_formatter().set_useOffset(False)
        if values.max() - values.min() < 0.05:  # a joint that barely moves: no 1e-16 axis
            centre = 0.5 * (values.max() + values.min())
            ax.set_ylim(centre - 0.1, centre + 0.1)
        joint = limits.names[j] if limits is not None else f"joint {j + 1}"
        heading = f"{prefix}{j + 1} ({joint})"
        if limits is not None and prefix == "q":
            lo, hi = limits.lower[j], limits.upper[j]
            shown = [limit_in_view(limit, values.min(), values.max()) for limit in (lo, hi)]
            for limit, visible in zip((lo, hi), shown):
                if visible:
                    ax.axhline(limit, **lib.LIMIT_STYLE, label="limit")
            heading += f"\nlimits [{lo:.3g}, {hi:.3g}] {unit}"
            if not all(shown):
                heading += " (gauge on the right)"
                draw_limit_gauge(ax, values, lo, hi)
                gauges = True
        elif limits is not None:
            limit = (limits.velocity if prefix == "qd" else limits.acceleration)[j]
            ax.axhline(limit, **lib.LIMIT_STYLE, label="limit")
            ax.axhline(-limit, **lib.LIMIT_STYLE)
            ax.set_ylim(-1.12 * limit, 1.12 * limit)
            heading += (f"\nlimit ±{limit:.3g} {unit}, peak |{prefix}{j + 1}| = "
                        f"{100 * np.abs(values).max() / limit:.1f}% of it")
        mark_pose_times(ax, pose_times)
        ax.set_title(heading, fontsize=9.5, pad=12 if pose_times else 6)
        ax.set_ylabel(f"{quantity} ({unit})")
        ax.grid(True, alpha=0.3)
        if j >= 3:
            ax.set_xlabel("time (s)")
    legend = [Line2D([], [], color="#1f77b4", linewidth=1.5, label=quantity)]
    if limits is not None:
        legend.append(Line2D([], [], **lib.LIMIT_STYLE, label="joint limit"))
        if gauges:
            legend.append(Patch(color="#1f77b4", alpha=0.8, label="range used (gauge)"))
    if pose_times:
        legend.append(Line2D([], [], color="grey", linestyle=":", label="tool at an imposed pose"))
    figure.legend(handles=legend, loc="lower center", fontsize=9, ncol=len(legend))
    if limits is None:
        title += " (no scenario: limits unknown)"
    plural = "velocities" if quantity == "velocity" else quantity + "s"
    figure.suptitle(f"Joint {plural} against time - {title}")
    figure.tight_layout(rect=(0, 0.04, 1, 0.96))
    return lib.save(figure, path)


def plot_convergence(history, title, path):
    figure, ax = plt.subplots(figsize=(10, 5.5))
    iteration = history["iteration"]
    best = history["best_cost"]
    mean = history.get("mean_cost")
    ax.plot(iteration, best, color="#1f77b4", linewidth=2, label="best cost so far")
    if mean is not None and np.isfinite(mean).any():
        ax.plot(iteration, mean, color="#1f77b4", linewidth=1.2, linestyle="--", alpha=0.8,
                label="population mean cost")
    if lib.use_log_scale(best, mean):
        ax.set_yscale("log")
    evaluations = history["evaluations"]
    if len(iteration) >= 2 and np.all(np.diff(iteration) > 0) and np.all(np.diff(evaluations) > 0):
        top = ax.secondary_xaxis("top", functions=(
            lambda i: np.interp(i, iteration, evaluations),
            lambda e: np.interp(e, evaluations, iteration)))
        top.set_xlabel("evaluations")
    ax.annotate(f"final best {best[-1]:.4g}", (iteration[-1], best[-1]),
                textcoords="offset points", xytext=(-10, 12), ha="right", fontsize=9)
    ax.set_xlabel("iteration")
    ax.set_ylabel("cost (cost units)")
    ax.set_title(f"Convergence - {title}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return lib.save(figure, path)


def plot_result(result_dir, scenario_file=None, out_dir=None):
    """Writes every plot of result_dir into out_dir (default: result_dir); returns the paths."""
    lib.check_result_dir(result_dir)
    out_dir = out_dir or result_dir
    os.makedirs(out_dir, exist_ok=True)
    result = lib.read_result(result_dir)
    trajectory = lib.read_trajectory(result_dir)
    history = lib.read_history(result_dir)
    scenario_path = lib.scenario_path_of(result, result_dir, scenario_file)
    scenario = lib.ScenarioInfo(scenario_path) if scenario_path else None
    if scenario is None:
        print(f"plot_result: warning: no scenario file for '{result_dir}' (give --scenario): "
              "plots without obstacles, imposed poses and limits", file=sys.stderr)
    limits = scenario.joint_limits() if scenario else None
    summary = lib.summarise(result, result_dir, trajectory)
    if summary["scenario"] == "?" and scenario is not None:
        summary["scenario"] = scenario.name
    title = run_title(summary)
    poses = lib.imposed_poses(scenario, trajectory)
    pose_times = lib.times_at_poses(trajectory, poses)

    def out(name):
        return os.path.join(out_dir, name)

    return [
        plot_path_3d(trajectory, scenario, poses, control_polygon(result), title,
                     out("path_3d.png")),
        plot_path_projections(trajectory, scenario, poses, title, out("path_xy.png")),
        plot_quaternions(trajectory, poses, pose_times, title, out("quaternions.png")),
        plot_joint_quantity(trajectory, limits, pose_times, "q", "position", "rad", title,
                            out("joints.png")),
        plot_joint_quantity(trajectory, limits, pose_times, "qd", "velocity", "rad/s", title,
                            out("velocities.png")),
        plot_joint_quantity(trajectory, limits, pose_times, "qdd", "acceleration", "rad/s²",
                            title, out("accelerations.png")),
        plot_convergence(history, title, out("convergence.png")),
    ]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("result_dir", help="result directory written by `trajswarm plan --out`")
    parser.add_argument("--scenario", help="scenario YAML (default: the path in result.json)")
    parser.add_argument("--out", help="folder for the PNG files (default: the result directory)")
    args = parser.parse_args(argv)
    try:
        for path in plot_result(args.result_dir, args.scenario, args.out):
            print(path)
    except lib.PlotInputError as error:
        print(f"plot_result: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
