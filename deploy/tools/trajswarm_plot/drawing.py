"""Drawing on matplotlib axes (Agg backend: files only, never a display): obstacles and poses in
3D and in projection, the arm, views, colours, ticks and labels, saving a figure."""

import math

import matplotlib

matplotlib.use("Agg")  # files only, never a display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from .geometry import convex_hull, tool_axis  # noqa: E402

AXIS_NAMES = ("x", "y", "z")


# One colour per obstacle (cycled), distinct from the path colours.
OBSTACLE_COLOURS = ["#8c564b", "#7f7f7f", "#bcbd22", "#e377c2", "#17becf", "#9467bd"]

# One colour per algorithm in the comparison plots; others cycle through the default cycle.
ALGORITHM_COLOURS = {"ga": "#1f77b4", "pso": "#ff7f0e", "sa": "#2ca02c"}

LIMIT_STYLE = dict(color="red", linestyle="--", linewidth=1.0)


def obstacle_colour(index):
    return OBSTACLE_COLOURS[index % len(OBSTACLE_COLOURS)]


def algorithm_colour(name, index):
    if name in ALGORITHM_COLOURS:
        return ALGORITHM_COLOURS[name]
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return cycle[(index + 3) % len(cycle)]


def draw_obstacles_3d(ax, obstacles):
    """Translucent surfaces with a darker wireframe, so the path stays visible behind them."""
    for i, obstacle in enumerate(obstacles):
        colour = obstacle_colour(i)
        if obstacle.shape in ("sphere", "cylinder"):
            X, Y, Z = obstacle.surface_grids()
            ax.plot_surface(X, Y, Z, color=colour, alpha=0.35, linewidth=0, shade=True)
            ax.plot_wireframe(X, Y, Z, color=colour, linewidth=0.4, alpha=0.8,
                              rstride=max(1, X.shape[0] // 6), cstride=2)
        faces = obstacle.faces()
        if faces:
            ax.add_collection3d(Poly3DCollection(faces, facecolor=colour, alpha=0.3,
                                                 edgecolor=colour, linewidth=1.0))
        # A proxy artist for the legend (surfaces have none).
        ax.plot([], [], [], color=colour, linewidth=6, alpha=0.5, label=obstacle.description())


def draw_obstacles_2d(ax, obstacles, axes_indices, with_labels=True):
    """Filled outlines of the obstacles' projections onto the plane of axes_indices (e.g. (0, 1)
    for the top view x-y)."""
    for i, obstacle in enumerate(obstacles):
        hull = convex_hull(obstacle.outline_points()[:, list(axes_indices)])
        colour = obstacle_colour(i)
        ax.fill(hull[:, 0], hull[:, 1], facecolor=colour, alpha=0.3, edgecolor=colour,
                linewidth=1.5, hatch="//", label=obstacle.description() if with_labels else None)


POSE_MARKERS = {"start": ("o", "#2ca02c"), "goal": ("s", "#d62728")}

VIA_MARKER = ("D", "#9467bd")


def pose_marker(pose):
    return POSE_MARKERS.get(pose.label, VIA_MARKER)


def draw_poses_3d(ax, poses, arrow_length=0.12):
    for pose in poses:
        if pose.position is None:
            continue
        marker, colour = pose_marker(pose)
        p = pose.position
        ax.scatter([p[0]], [p[1]], [p[2]], marker=marker, s=60, color=colour, edgecolor="black",
                   depthshade=False, zorder=10, label=f"{pose.label} ({p[0]:.2f}, {p[1]:.2f}, "
                   f"{p[2]:.2f})")
        ax.text(p[0], p[1], p[2] + 0.05, pose.label, fontsize=9, zorder=11)
        if pose.orientation is not None:
            a = tool_axis(pose.orientation) * arrow_length
            ax.quiver(p[0], p[1], p[2], a[0], a[1], a[2], color=colour, linewidth=1.5,
                      arrow_length_ratio=0.3)


def draw_poses_2d(ax, poses, axes_indices, with_labels=False):
    placed = []  # projected positions already labelled: poses that coincide share one label
    for pose in poses:
        if pose.position is None:
            continue
        marker, colour = pose_marker(pose)
        u, v = pose.position[list(axes_indices)]
        ax.scatter([u], [v], marker=marker, s=50, color=colour, edgecolor="black", zorder=10,
                   label=pose.label if with_labels else None)
        stacked = sum(1 for (pu, pv) in placed if abs(pu - u) < 0.03 and abs(pv - v) < 0.03)
        placed.append((u, v))
        ax.annotate(pose.label, (u, v), textcoords="offset points", xytext=(6, 5 - 11 * stacked),
                    fontsize=8)


def set_equal_aspect_3d(ax, points, margin=0.05):
    """Equal scale on the three axes around the given (n, 3) points."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    half = max((hi - lo).max() / 2, 1e-3) * (1 + margin)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(max(centre[2] - half, min(lo[2], 0.0)), centre[2] + half)
    zlo, zhi = ax.get_zlim()
    # A little zoomed out, so that the z label is not cut at the figure's edge.
    ax.set_box_aspect((2 * half, 2 * half, zhi - zlo), zoom=0.95)


def set_view_3d(ax, title, elevation, azimuth):
    """Camera, labels and title. A nearly horizontal view is drawn orthographic (an elevation
    drawing) without the foreshortened depth axis's labels."""
    ax.view_init(elev=elevation, azim=azimuth)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    if abs(elevation) < 15:
        ax.set_proj_type("ortho")
        depth_axis = ax.xaxis if abs(math.sin(math.radians(azimuth))) < 0.5 else ax.yaxis
        depth_axis.set_ticks([])
        depth_axis.set_label_text("")
    ax.set_title(title, y=0.98)


def scene_points(paths, obstacles, poses):
    """Every point the 3D view must contain: the paths, the obstacles' outlines, the poses."""
    chunks = [np.column_stack([p[c] for c in ("x", "y", "z")]) for p in paths]
    chunks += [o.outline_points(12) for o in obstacles]
    chunks += [pose.position.reshape(1, 3) for pose in poses if pose.position is not None]
    return np.vstack(chunks)


def use_log_scale(*series):
    """Log y when every finite value is positive and they span more than a factor of 20."""
    values = np.concatenate([np.asarray(s, float) for s in series if s is not None and len(s)])
    values = values[np.isfinite(values)]
    if values.size == 0 or values.min() <= 0:
        return False
    return values.max() / values.min() > 20


def save(figure, path):
    figure.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(figure)
    return path


def sphere_grid(centre, radius, resolution=10):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, resolution),
                       np.linspace(0, np.pi, resolution // 2 + 1))
    return (centre[0] + radius * np.cos(u) * np.sin(v), centre[1] + radius * np.sin(u) * np.sin(v),
            centre[2] + radius * np.cos(v))


def draw_arm_3d(ax, arm, q, colour, label=None, alpha=0.18, tool_length=0.15):
    """The arm at q: its collision spheres (translucent wireframes, the shapes the clearance is
    measured on), the kinematic skeleton through the joint origins and the tool axis (arrow)."""
    placed = arm.fk(q)
    for centre, radius in zip(placed["spheres"], arm.radii):
        X, Y, Z = sphere_grid(centre, radius)
        ax.plot_surface(X, Y, Z, color=colour, alpha=alpha, linewidth=0, shade=True)
        ax.plot_wireframe(X, Y, Z, color=colour, linewidth=0.3, alpha=min(1.0, 2.5 * alpha))
    joints = placed["joints"]
    ax.plot(joints[:, 0], joints[:, 1], joints[:, 2], color=colour, linewidth=2.5,
            marker="o", markersize=3, label=label, zorder=8)
    R, p = placed["flange"]
    a = R[:, 2] * tool_length
    ax.quiver(p[0], p[1], p[2], a[0], a[1], a[2], color="black", linewidth=1.5,
              arrow_length_ratio=0.3)
    return placed


def draw_closest_pair_3d(ax, approach):
    a, b = approach["sphere_point"], approach["obstacle_point"]
    ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color="red", linewidth=2.5, zorder=12)
    ax.scatter([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color="red", s=30, edgecolor="black",
               depthshade=False, zorder=13,
               label=f"closest pair: {approach['clearance'] * 1000:.1f} mm "
                     f"({approach['link']} - {approach['obstacle']}, t = {approach['t']:.3f} s)")


def evaluation_ticks(iteration, evaluations, count=6):
    """Top-axis ticks of a convergence plot: 'nice' evaluation counts within the history's range,
    placed at the iteration where the history reaches them (linear between rows). Returns
    (positions in iterations, labels)."""
    iteration = np.asarray(iteration, float)
    evaluations = np.asarray(evaluations, float)
    lo, hi = evaluations[0], evaluations[-1]
    if hi <= lo:
        return [], []
    raw = (hi - lo) / count
    magnitude = 10 ** math.floor(math.log10(raw))
    step = next(m * magnitude for m in (1, 2, 2.5, 5, 10) if m * magnitude >= raw)
    values = np.arange(math.ceil(lo / step) * step, hi + 1e-9, step)
    positions = np.interp(values, evaluations, iteration)
    return list(positions), [f"{int(v):,}" for v in values]


def mean_cost_label(algorithm):
    """What history.csv's mean_cost is for each algorithm (common/include/trajswarm/optim/optimizer.hpp):
    SA has no population, its mean is over the neighbours of one step."""
    return {"ga": "population mean cost (after replacement)",
            "pso": "swarm mean cost (current particles)",
            "sa": "mean cost of the step's neighbours (SA has no population)"}.get(
                algorithm, "mean cost of the iteration's candidates")


def plot_projections(path, title, projections, figsize, obstacles, poses, draw_paths,
                     mark_base=False):
    """One figure of 2D views of the scene, one per (view name, (i, j)) of projections (i, j: the
    axes shown): obstacles, draw_paths(ax, i, j) for the caller's tool paths, the imposed poses
    (labelled in the first view), the robot base in the top view when mark_base, the floor in
    views that show z. The legend is the first view's. Returns path."""
    figure, axes = plt.subplots(1, len(projections), figsize=figsize)
    for k, (ax, (view, (i, j))) in enumerate(zip(axes, projections)):
        draw_obstacles_2d(ax, obstacles, (i, j), with_labels=(k == 0))
        draw_paths(ax, i, j)
        draw_poses_2d(ax, poses, (i, j), with_labels=(k == 0))
        if mark_base and i == 0 and j == 1:
            ax.scatter([0], [0], marker="^", color="black", s=60, label="robot base")
        if j == 2:
            ax.axhline(0, color="black", linewidth=0.8)  # the floor
        ax.set_xlabel(f"{AXIS_NAMES[i]} (m)")
        ax.set_ylabel(f"{AXIS_NAMES[j]} (m)")
        ax.set_title(view)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    figure.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8)
    figure.suptitle(title)
    figure.subplots_adjust(bottom=0.22, top=0.88, wspace=0.25)
    return save(figure, path)
