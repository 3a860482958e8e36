#!/usr/bin/python3
"""Draws the plots of one trajswarm result directory (trajectory.csv, history.csv, result.json)
as PNG files in that directory: path_3d.png, path_xy.png, quaternions.png, joints.png,
velocities.png, accelerations.png, jerk.png, tool_speed.png, convergence.png, arm.png, and with
--animate arm_animation.gif. See docs/plots.md.

Usage: plot_result.py RESULT_DIR [--scenario FILE] [--out DIR] [--animate [--frames N]]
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

import trajswarm_plot as lib  # noqa: E402
from trajswarm_plot import plt  # noqa: E402

VIEWS_3D = [("perspective", 25, -50), ("seen from the front (+x)", 6, 2)]
PROJECTIONS = [("top view", (0, 1)), ("front view (from +x)", (1, 2)), ("side view", (0, 2))]
AXIS_NAMES = lib.AXIS_NAMES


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


def clip_to_box(points, lo, hi):
    """points with every point outside the box [lo, hi] replaced by NaN (matplotlib's 3D axes
    do not clip lines, so the control polygon would be drawn over the margins)."""
    clipped = np.array(points, dtype=float)
    outside = np.any((clipped < lo) | (clipped > hi), axis=1)
    clipped[outside] = np.nan
    return clipped, int(outside.sum())


def plot_path_3d(trajectory, scenario, poses, polygon, approach, title, path):
    obstacles = scenario.obstacles if scenario else []
    # The view is fitted to the path, the obstacles and the poses, not to the control polygon.
    points = lib.scene_points([trajectory], obstacles, poses)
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
        lib.draw_poses_3d(ax, poses)
        lib.set_equal_aspect_3d(ax, points)
        if polygon is not None:
            lo = np.array([ax.get_xlim()[0], ax.get_ylim()[0], ax.get_zlim()[0]])
            hi = np.array([ax.get_xlim()[1], ax.get_ylim()[1], ax.get_zlim()[1]])
            shown, hidden = clip_to_box(polygon, lo, hi)
            note = f", {hidden} point(s) outside the view not drawn" if hidden else ""
            ax.plot(shown[:, 0], shown[:, 1], shown[:, 2], color="grey", linewidth=0.8,
                    linestyle="--", marker="x", markersize=4, alpha=0.7,
                    label=f"NURBS control polygon{note}")
        if approach is not None:
            lib.draw_closest_pair_3d(ax, approach)
        lib.set_view_3d(ax, view, elevation, azimuth)
        if k == 0:
            handles, labels = ax.get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=True)
    figure.suptitle(f"Tool path with obstacles - {title}")
    figure.subplots_adjust(left=0.0, right=0.97, bottom=0.1, top=0.97, wspace=0.0)
    return lib.save(figure, path)


ARM_COLOURS = {"start": "#2ca02c", "goal": "#d62728", "closest approach": "#ff7f0e"}


def arm_configurations(trajectory, pose_times, approach):
    """[(label, row)]: the rows where the tool passes the start, the vias and the goal, and the
    row of the closest approach."""
    configurations = [(pose.label, row) for pose, _, row in pose_times]
    if approach is not None:
        configurations.append(("closest approach", approach["row"]))
    return configurations


def plot_arm(trajectory, scenario, arm, poses, pose_times, approach, title, path):
    """One 3D panel per configuration: the arm's collision spheres, skeleton and tool axis, the
    obstacles, the tool path; the closest pair on the closest-approach panel and on a zoomed
    panel around it."""
    obstacles = scenario.obstacles if scenario else []
    configurations = arm_configurations(trajectory, pose_times, approach)
    panels = configurations + ([("zoom", approach["row"])] if approach is not None else [])
    columns = 2 if len(panels) in (2, 4) else min(3, len(panels))
    rows = (len(panels) + columns - 1) // columns
    figure = plt.figure(figsize=(6.4 * columns, 5.6 * rows + 0.8))
    fitted = np.vstack([lib.scene_points([trajectory], obstacles, poses),
                        lib.arm_points(arm, trajectory, [r for _, r in configurations])])
    xyz = lib.path_points(trajectory)
    legend = {}
    for k, (label, row) in enumerate(panels):
        if label == "zoom":
            draw_closest_zoom(figure.add_subplot(rows, columns, k + 1), trajectory, scenario,
                              arm, approach)
            continue
        ax = figure.add_subplot(rows, columns, k + 1, projection="3d")
        lib.draw_obstacles_3d(ax, obstacles)
        ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color="#1f77b4", linewidth=1.5, alpha=0.8,
                label="tool path")
        name = label
        colour = ARM_COLOURS.get(name, "#9467bd")
        lib.draw_arm_3d(ax, arm, lib.joints_at(trajectory, row), colour, label=f"arm at {name}")
        heading = f"{name}, t = {trajectory['t'][row]:.3f} s"
        if name == "closest approach":
            lib.draw_closest_pair_3d(ax, approach)
            heading += (f"\nclearance {approach['clearance'] * 1000:.1f} mm "
                        f"({approach['link']} sphere - {approach['obstacle']})")
        lib.set_equal_aspect_3d(ax, fitted)
        lib.set_view_3d(ax, heading, 22, -35)
        for handle, text in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(text, handle)
    figure.legend(list(legend.values()), list(legend.keys()), loc="lower center", ncol=3,
                  fontsize=8)
    closest = ("the closest approach" if approach is not None
               else "no closest approach (no obstacles)")
    figure.suptitle(f"The arm (collision spheres, skeleton, tool axis) at the imposed poses; "
                    f"{closest} - {title}", fontsize=11)
    figure.subplots_adjust(left=0.0, right=0.98, bottom=0.08, top=0.92, wspace=0.05, hspace=0.12)
    return lib.save(figure, path)


def draw_closest_zoom(ax, trajectory, scenario, arm, approach, half=0.3):
    """A 2D projection, 2 x `half` wide, around the closest pair: seen along the coordinate axis
    most perpendicular to the pair, so the gap shows nearly at full length. Spheres project to
    circles of their radius, obstacles to their outlines."""
    from matplotlib.patches import Circle

    direction = approach["obstacle_point"] - approach["sphere_point"]
    hidden = int(np.argmin(np.abs(direction)))  # the viewing axis
    i, j = [a for a in range(3) if a != hidden]
    lib.draw_obstacles_2d(ax, scenario.obstacles, (i, j), with_labels=False)
    placed = arm.fk(lib.joints_at(trajectory, approach["row"]))
    for k, (centre, radius) in enumerate(zip(placed["spheres"], arm.radii)):
        closest = k == approach["sphere"]
        ax.add_patch(Circle((centre[i], centre[j]), radius, fill=closest, alpha=0.3 if closest
                            else 0.9, facecolor="#ff7f0e", edgecolor="#ff7f0e",
                            linewidth=1.5 if closest else 0.8))
    xyz = lib.path_points(trajectory)
    ax.plot(xyz[:, i], xyz[:, j], color="#1f77b4", linewidth=1.5)
    a, b = approach["sphere_point"], approach["obstacle_point"]
    ax.plot([a[i], b[i]], [a[j], b[j]], color="red", linewidth=2.5, marker="o",
            markeredgecolor="black")
    centre = (a + b) / 2
    ax.set_xlim(centre[i] - half, centre[i] + half)
    ax.set_ylim(centre[j] - half, centre[j] + half)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{AXIS_NAMES[i]} (m)")
    ax.set_ylabel(f"{AXIS_NAMES[j]} (m)")
    ax.grid(True, alpha=0.3)
    ax.set_title(f"closest approach, zoomed: seen along {AXIS_NAMES[hidden]}\n"
                 f"{approach['link']} sphere (filled) - {approach['obstacle']}: "
                 f"{approach['clearance'] * 1000:.1f} mm in 3D", fontsize=10)


def plot_tool_speed(trajectory, pose_times, title, path):
    t = trajectory["t"]
    speed = lib.tool_speed(trajectory)
    figure, ax = plt.subplots(figsize=(10, 4.8))
    ax.plot(t, speed, color="#1f77b4", linewidth=2, label="tool speed |dp/dt|")
    peak = int(np.argmax(speed))
    ax.scatter([t[peak]], [speed[peak]], color="black", zorder=5)
    ax.annotate(f"peak {speed[peak]:.3f} m/s at t = {t[peak]:.3f} s", (t[peak], speed[peak]),
                textcoords="offset points", xytext=(8, -14), fontsize=9)
    mark_pose_times(ax, pose_times)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tool speed (m/s)")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    ax.set_title(f"Tool (flange) speed, central differences of trajectory.csv - {title}",
                 fontsize=10, pad=18)
    return lib.save(figure, path)


def plot_jerk(trajectory, limits, pose_times, title, path):
    t = trajectory["t"]
    jerk = lib.joint_jerk(trajectory)
    figure, axes = plt.subplots(3, 2, figsize=(13, 9), sharex=True)
    for j, ax in enumerate(axes.flat):
        name = limits.names[j] if limits else f"joint {j + 1}"
        ax.plot(t, jerk[:, j], color="#9467bd", linewidth=1.2)
        ax.axhline(0, color="black", linewidth=0.5)
        peak = float(np.max(np.abs(jerk[:, j])))
        if peak < 1e-6:  # a joint that does not move: rounding noise only
            ax.set_ylim(-1, 1)
            ax.set_title(f"{name}: does not move (|jerk| < 1e-6 rad/s³)", fontsize=9)
        else:
            ax.set_title(f"{name}: peak |jerk| {peak:.3g} rad/s³", fontsize=9)
        ax.set_ylabel(f"d³q{j + 1}/dt³ (rad/s³)", fontsize=8)
        mark_pose_times(ax, pose_times)
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    figure.suptitle(f"Joint jerk (central differences of the accelerations) - {title}")
    figure.tight_layout(rect=(0, 0, 1, 0.96))
    return lib.save(figure, path)


def plot_path_projections(trajectory, scenario, poses, title, path):
    xyz = lib.path_points(trajectory)

    def draw_path(ax, i, j):
        ax.plot(xyz[:, i], xyz[:, j], color="#1f77b4", linewidth=2, label="tool path")

    return lib.plot_projections(path, f"Tool path, projections - {title}", PROJECTIONS, (16, 5.5),
                                scenario.obstacles if scenario else [], poses, draw_path,
                                mark_base=True)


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
            if not all(shown) and np.isfinite(lo) and np.isfinite(hi):  # no gauge of infinity
                heading += " (gauge on the right)"
                draw_limit_gauge(ax, values, lo, hi)
                gauges = True
        elif limits is not None and np.isfinite(
                (limits.velocity if prefix == "qd" else limits.acceleration)[j]):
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


def plot_convergence(history, algorithm, title, path):
    figure, ax = plt.subplots(figsize=(10, 5.5))
    iteration = history["iteration"]
    best = history["best_cost"]
    mean = history.get("mean_cost")
    ax.plot(iteration, best, color="#1f77b4", linewidth=2, label="best cost so far")
    if mean is not None and np.isfinite(mean).any():
        ax.plot(iteration, mean, color="#1f77b4", linewidth=1.2, linestyle="--", alpha=0.8,
                label=lib.mean_cost_label(algorithm))
    if lib.use_log_scale(best, mean):
        ax.set_yscale("log")
    # The top axis: ticks at the iterations where the evaluation count reaches round numbers
    # (history.csv's own counts, linear between its rows), on the same scale as the bottom axis.
    positions, labels = lib.evaluation_ticks(iteration, history["evaluations"])
    if positions:
        top = ax.secondary_xaxis("top")
        top.set_xticks(positions)
        top.set_xticklabels(labels)
        top.set_xlabel("evaluations (history.csv)")
    ax.annotate(f"final best {best[-1]:.4g}", (iteration[-1], best[-1]),
                textcoords="offset points", xytext=(-10, 12), ha="right", fontsize=9)
    ax.set_xlabel("iteration")
    ax.set_ylabel("cost (cost units)")
    ax.set_title(f"Convergence - {title}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return lib.save(figure, path)


def animation_rows(rows, frames):
    """`frames` row indices spread evenly over 0..rows-1, first and last included."""
    return [int(round(k * (rows - 1) / (frames - 1))) for k in range(frames)]


def animate_arm(trajectory, scenario, arm, poses, approach, title, path, frames):
    """A GIF of the arm moving along the trajectory: `frames` frames at evenly spaced rows of
    trajectory.csv, played at the trajectory's own speed (frame duration = duration / (frames - 1),
    at least 20 ms). Returns the path; the file has exactly `frames` frames."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    obstacles = scenario.obstacles if scenario else []
    rows = animation_rows(len(trajectory["t"]), frames)
    fitted = np.vstack([lib.scene_points([trajectory], obstacles, poses),
                        lib.arm_points(arm, trajectory, rows[:: max(1, len(rows) // 8)] + rows[-1:])])
    xyz = lib.path_points(trajectory)
    figure = plt.figure(figsize=(7, 6))
    ax = figure.add_subplot(1, 1, 1, projection="3d")

    def draw(k):
        ax.cla()
        row = rows[k]
        lib.draw_obstacles_3d(ax, obstacles)
        ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color="#1f77b4", linewidth=1.2, alpha=0.6)
        ax.plot(xyz[: row + 1, 0], xyz[: row + 1, 1], xyz[: row + 1, 2], color="#1f77b4",
                linewidth=2.5)
        lib.draw_arm_3d(ax, arm, lib.joints_at(trajectory, row), "#ff7f0e", alpha=0.22)
        if approach is not None and row == approach["row"]:
            lib.draw_closest_pair_3d(ax, approach)
        lib.draw_poses_3d(ax, poses)
        lib.set_equal_aspect_3d(ax, fitted)
        lib.set_view_3d(ax, f"t = {trajectory['t'][row]:.3f} s (frame {k + 1}/{frames})", 22, -35)
        return []

    duration = float(trajectory["t"][-1] - trajectory["t"][0])
    interval_ms = max(20.0, 1000.0 * duration / (frames - 1))
    figure.suptitle(f"Arm along the trajectory - {title}", fontsize=9)
    animation = FuncAnimation(figure, draw, frames=frames, interval=interval_ms, blit=False)
    animation.save(path, writer=PillowWriter(fps=1000.0 / interval_ms), dpi=80)
    plt.close(figure)
    return path


def plot_result(result_dir, scenario_file=None, out_dir=None, animate_frames=0):
    """Writes every plot of result_dir into out_dir (default: result_dir); returns the paths.
    With animate_frames > 0 also the animation arm_animation.gif with that many frames."""
    lib.check_result_dir(result_dir)
    out_dir = out_dir or result_dir
    os.makedirs(out_dir, exist_ok=True)
    result = lib.read_result(result_dir)
    trajectory = lib.read_trajectory(result_dir)
    history = lib.read_history(result_dir)
    scenario_path = lib.scenario_path_of(result, result_dir, scenario_file)
    scenario = lib.ScenarioInfo(scenario_path) if scenario_path else None
    limits = lib.joint_limits_of(result, scenario)
    if scenario is None:
        missing = "obstacles, imposed poses, limits" if limits is None else "obstacles, imposed poses"
        print(f"plot_result: warning: no scenario file for '{result_dir}' (give --scenario): "
              f"plots without {missing} and the arm", file=sys.stderr)
    arm = None
    if scenario is not None and scenario.urdf and os.path.isfile(scenario.urdf):
        arm = lib.ArmGeometry(scenario.urdf, scenario.base_link, scenario.tip_link)
    approach = lib.closest_approach(arm, trajectory, scenario.obstacles) if arm else None
    summary = lib.summarise(result, result_dir, trajectory)
    if summary["scenario"] == "?" and scenario is not None:
        summary["scenario"] = scenario.name
    title = run_title(summary)
    poses = lib.imposed_poses(scenario, trajectory)
    pose_times = lib.times_at_poses(trajectory, poses)

    def out(name):
        return os.path.join(out_dir, name)

    paths = [
        plot_path_3d(trajectory, scenario, poses, control_polygon(result), approach, title,
                     out("path_3d.png")),
        plot_path_projections(trajectory, scenario, poses, title, out("path_xy.png")),
        plot_quaternions(trajectory, poses, pose_times, title, out("quaternions.png")),
        plot_joint_quantity(trajectory, limits, pose_times, "q", "position", "rad", title,
                            out("joints.png")),
        plot_joint_quantity(trajectory, limits, pose_times, "qd", "velocity", "rad/s", title,
                            out("velocities.png")),
        plot_joint_quantity(trajectory, limits, pose_times, "qdd", "acceleration", "rad/s²",
                            title, out("accelerations.png")),
        plot_jerk(trajectory, limits, pose_times, title, out("jerk.png")),
        plot_tool_speed(trajectory, pose_times, title, out("tool_speed.png")),
        plot_convergence(history, summary["algorithm"], title, out("convergence.png")),
    ]
    if arm is not None:
        paths.append(plot_arm(trajectory, scenario, arm, poses, pose_times, approach, title,
                              out("arm.png")))
    else:
        print("plot_result: warning: no robot description: arm.png not drawn", file=sys.stderr)
    if animate_frames:
        if arm is None:
            raise lib.PlotInputError("--animate needs the scenario's robot description (URDF)")
        paths.append(animate_arm(trajectory, scenario, arm, poses, approach, title,
                                 out("arm_animation.gif"), animate_frames))
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("result_dir", help="result directory written by `trajswarm plan --out`")
    parser.add_argument("--scenario", help="scenario YAML (default: the path in result.json)")
    parser.add_argument("--out", help="folder for the PNG files (default: the result directory)")
    parser.add_argument("--animate", action="store_true",
                        help="also write arm_animation.gif, the arm moving along the trajectory")
    parser.add_argument("--frames", type=int, default=40,
                        help="frames of the animation (2-1000, default 40)")
    args = parser.parse_args(argv)
    if not 2 <= args.frames <= 1000:
        print(f"plot_result: error: --frames must be in [2, 1000], got {args.frames}",
              file=sys.stderr)
        return 2
    return lib.print_outputs(
        "plot_result",
        lambda: plot_result(args.result_dir, args.scenario, args.out,
                            args.frames if args.animate else 0),
        lambda path: f"{path} ({args.frames} frames)" if path.endswith(".gif") else path)


if __name__ == "__main__":
    sys.exit(main())
