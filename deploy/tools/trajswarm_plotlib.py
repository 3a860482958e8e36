"""Shared helpers of the trajswarm plot tools: reading a result directory (trajectory.csv,
history.csv, result.json), the scenario it refers to (obstacles, imposed poses, robot files), the
robot's joint limits (URDF and limits YAML), and drawing obstacles in 3D and in projection.

Only the standard library, numpy, matplotlib (Agg backend) and PyYAML. See docs/plots.md.
"""

import csv
import json
import math
import os
import xml.etree.ElementTree as ElementTree

import matplotlib

matplotlib.use("Agg")  # files only, never a display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

TRAJECTORY_FILE = "trajectory.csv"
HISTORY_FILE = "history.csv"
RESULT_FILE = "result.json"
JOINTS = 6

# One colour per obstacle (cycled), distinct from the path colours.
OBSTACLE_COLOURS = ["#8c564b", "#7f7f7f", "#bcbd22", "#e377c2", "#17becf", "#9467bd"]
# One colour per algorithm in the comparison plots; others cycle through the default cycle.
ALGORITHM_COLOURS = {"ga": "#1f77b4", "pso": "#ff7f0e", "sa": "#2ca02c"}
LIMIT_STYLE = dict(color="red", linestyle="--", linewidth=1.0)


class PlotInputError(Exception):
    """A missing or malformed input file; the tools print it and exit with code 2."""


# ---------------------------------------------------------------------------------------------
# Result files


def read_csv_columns(path, required=()):
    """Reads a CSV file with a header line into {column: numpy array of floats}."""
    if not os.path.isfile(path):
        raise PlotInputError(f"missing file '{path}'")
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        try:
            header = [name.strip() for name in next(reader)]
        except StopIteration:
            raise PlotInputError(f"'{path}' is empty") from None
        rows = []
        for line_number, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != len(header):
                raise PlotInputError(
                    f"'{path}' line {line_number}: {len(row)} fields, header has {len(header)}")
            try:
                rows.append([float(v) if v.strip() not in ("", "null", "None") else math.nan
                             for v in row])
            except ValueError as error:
                raise PlotInputError(f"'{path}' line {line_number}: {error}") from None
    missing = [name for name in required if name not in header]
    if missing:
        raise PlotInputError(f"'{path}' lacks column(s) {', '.join(missing)}")
    data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return {name: data[:, i] for i, name in enumerate(header)}


def trajectory_columns():
    names = ["t"]
    for prefix in ("q", "qd", "qdd"):
        names += [f"{prefix}{j}" for j in range(1, JOINTS + 1)]
    return names + ["x", "y", "z", "qw", "qx", "qy", "qz"]


def read_trajectory(result_dir):
    trajectory = read_csv_columns(os.path.join(result_dir, TRAJECTORY_FILE), trajectory_columns())
    if len(trajectory["t"]) < 2:
        raise PlotInputError(f"'{os.path.join(result_dir, TRAJECTORY_FILE)}' has fewer than 2 rows")
    return trajectory


def read_history(result_dir):
    return read_csv_columns(os.path.join(result_dir, HISTORY_FILE),
                            ("iteration", "evaluations", "best_cost"))


def read_result(result_dir):
    path = os.path.join(result_dir, RESULT_FILE)
    if not os.path.isfile(path):
        raise PlotInputError(f"missing file '{path}'")
    try:
        with open(path) as handle:
            result = json.load(handle)
    except ValueError as error:
        raise PlotInputError(f"'{path}' is not valid JSON: {error}") from None
    if not isinstance(result, dict):
        raise PlotInputError(f"'{path}' must hold a JSON object")
    return result


def check_result_dir(result_dir):
    """Raises PlotInputError unless result_dir is a directory holding the three result files."""
    if not os.path.isdir(result_dir):
        raise PlotInputError(f"'{result_dir}' is not a directory")
    missing = [f for f in (TRAJECTORY_FILE, HISTORY_FILE, RESULT_FILE)
               if not os.path.isfile(os.path.join(result_dir, f))]
    if missing:
        raise PlotInputError(f"'{result_dir}' is not a result directory: missing "
                             + ", ".join(missing))


def lookup(document, *paths, default=None):
    """The value at the first dotted path ("cost.criteria.execution_time_s") present in document.
    None counts as absent, so that a JSON null falls through to the next candidate."""
    for path in paths:
        node = document
        for key in path.split("."):
            if isinstance(node, dict) and key in node:
                node = node[key]
            else:
                node = None
                break
        if node is not None:
            return node
    return default


def algorithm_name(result, result_dir):
    name = lookup(result, "algorithm.name", "algorithm")
    return name if isinstance(name, str) else os.path.basename(os.path.normpath(result_dir))


def scenario_name(result):
    name = lookup(result, "scenario.name", "scenario_name", "scenario")
    return name if isinstance(name, str) else "?"


def scenario_path_of(result, result_dir, override=None):
    """The scenario file of a result: `override` (--scenario) if given, else result.json's
    scenario_file (absolute, or relative to the current folder, the result folder or the
    repository holding these tools). None if neither exists."""
    if override:
        if not os.path.isfile(override):
            raise PlotInputError(f"--scenario: no such file '{override}'")
        return override
    path = lookup(result, "scenario_file", "scenario.path")
    if not isinstance(path, str) or not path:
        return None
    # `plan` records the path as given, relative to where it ran: most often the repository root.
    repository = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    for candidate in (path, os.path.join(result_dir, path), os.path.join(repository, path)):
        if os.path.isfile(candidate):
            return candidate
    return None


# ---------------------------------------------------------------------------------------------
# Scenario, robot limits


def unit_quaternion(values, what):
    q = np.array(values, dtype=float).reshape(4)
    norm = np.linalg.norm(q)
    if not np.isfinite(norm) or norm < 1e-9:
        raise PlotInputError(f"{what}: zero-norm quaternion")
    return q / norm


def rotation_matrix(quaternion_wxyz):
    w, x, y, z = quaternion_wxyz
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


class Obstacle:
    def __init__(self, entry, index):
        what = f"obstacles[{index}]"
        self.name = str(entry.get("name", f"obstacle {index}"))
        self.shape = entry.get("shape")
        if self.shape not in ("sphere", "box", "cylinder"):
            raise PlotInputError(f"{what}: unknown shape '{self.shape}'")
        self.position = np.array(entry["position"], dtype=float).reshape(3)
        self.rotation = rotation_matrix(
            unit_quaternion(entry.get("orientation", [1, 0, 0, 0]), f"{what}.orientation"))
        self.radius = float(entry.get("radius", 0.0))
        self.length = float(entry.get("length", 0.0))
        self.size = np.array(entry.get("size", [0, 0, 0]), dtype=float).reshape(3)

    def to_world(self, local_points):
        """(n, 3) local points -> (n, 3) base-frame points."""
        return local_points @ self.rotation.T + self.position

    def surface_grids(self, resolution=24):
        """The surface as (X, Y, Z) grids for plot_surface (sphere, cylinder side)."""
        if self.shape == "sphere":
            u, v = np.meshgrid(np.linspace(0, 2 * np.pi, resolution),
                               np.linspace(0, np.pi, resolution // 2 + 1))
            local = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1)
            local *= self.radius
        else:  # cylinder side
            u, h = np.meshgrid(np.linspace(0, 2 * np.pi, resolution),
                               np.linspace(-self.length / 2, self.length / 2, 2))
            local = np.stack([self.radius * np.cos(u), self.radius * np.sin(u), h], -1)
        world = self.to_world(local.reshape(-1, 3)).reshape(local.shape)
        return world[..., 0], world[..., 1], world[..., 2]

    def faces(self, resolution=24):
        """Flat faces as lists of (k, 3) polygons (box faces, cylinder caps)."""
        if self.shape == "box":
            h = self.size / 2
            corners = np.array([[sx * h[0], sy * h[1], sz * h[2]]
                                for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            world = self.to_world(corners)
            quads = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4],
                     [1, 3, 7, 5]]
            return [world[q] for q in quads]
        if self.shape == "cylinder":
            u = np.linspace(0, 2 * np.pi, resolution)
            caps = []
            for z in (-self.length / 2, self.length / 2):
                ring = np.stack([self.radius * np.cos(u), self.radius * np.sin(u),
                                 np.full_like(u, z)], -1)
                caps.append(self.to_world(ring))
            return caps
        return []

    def outline_points(self, resolution=48):
        """Points on the surface whose projection's convex hull is the shape's outline."""
        if self.shape == "box":
            return np.vstack(self.faces())
        if self.shape == "cylinder":
            return np.vstack(self.faces(resolution))
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, resolution),
                           np.linspace(0, np.pi, resolution // 2 + 1))
        local = self.radius * np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v),
                                        np.cos(v)], -1).reshape(-1, 3)
        return self.to_world(local)

    def description(self):
        if self.shape == "sphere":
            return f"{self.name} (sphere r={self.radius:g} m)"
        if self.shape == "cylinder":
            return f"{self.name} (cylinder r={self.radius:g}, l={self.length:g} m)"
        return f"{self.name} (box {' x '.join(f'{s:g}' for s in self.size)} m)"


class ImposedPose:
    def __init__(self, label, position, orientation):
        self.label = label
        self.position = None if position is None else np.array(position, float).reshape(3)
        self.orientation = None if orientation is None else unit_quaternion(orientation, label)


class ScenarioInfo:
    """What the plots need from a scenario file: obstacles, imposed poses, robot limits."""

    def __init__(self, path):
        try:
            with open(path) as handle:
                document = yaml.safe_load(handle)
        except (OSError, yaml.YAMLError) as error:
            raise PlotInputError(f"scenario '{path}': {error}") from None
        if not isinstance(document, dict):
            raise PlotInputError(f"scenario '{path}': not a YAML mapping")
        self.path = path
        self.name = str(document.get("name", os.path.splitext(os.path.basename(path))[0]))
        folder = os.path.dirname(os.path.abspath(path))
        try:
            self.obstacles = [Obstacle(o, i) for i, o in enumerate(document.get("obstacles") or [])]
            start = document.get("start") or {}
            goal = document.get("goal") or {}
            # A start given as joints has no written pose: the trajectory's first row supplies it.
            self.start = ImposedPose("start", start.get("position"), start.get("orientation"))
            self.vias = [ImposedPose(v.get("name", f"via {i}"), v["position"], v["orientation"])
                         for i, v in enumerate(document.get("vias") or [])]
            self.goal = ImposedPose("goal", goal["position"], goal["orientation"])
        except (KeyError, TypeError, ValueError) as error:
            raise PlotInputError(f"scenario '{path}': malformed entry ({error})") from None
        robot = document.get("robot") or {}
        self.urdf = self._resolve(folder, robot.get("urdf"))
        self.limits_file = self._resolve(folder, robot.get("limits"))
        self.base_link = robot.get("base_link", "base_link")
        self.tip_link = robot.get("tip_link", "tool0")

    @staticmethod
    def _resolve(folder, relative):
        if not relative:
            return None
        return relative if os.path.isabs(relative) else os.path.join(folder, relative)

    def joint_limits(self):
        """JointLimits from the scenario's robot files, or None without a readable URDF."""
        if not self.urdf or not os.path.isfile(self.urdf):
            return None
        return read_joint_limits(self.urdf, self.limits_file, self.base_link, self.tip_link)


def start_pose_from_trajectory(scenario, trajectory):
    """The start pose: written in the scenario, else the trajectory's first row (FK of the start
    joints, as the exporter writes it)."""
    if scenario is not None and scenario.start.position is not None:
        return scenario.start
    return ImposedPose("start", [trajectory[c][0] for c in ("x", "y", "z")],
                       [trajectory[c][0] for c in ("qw", "qx", "qy", "qz")])


def imposed_poses(scenario, trajectory):
    """[start, vias..., goal]; only the start (from the trajectory) without a scenario."""
    poses = [start_pose_from_trajectory(scenario, trajectory)]
    if scenario is not None:
        poses += scenario.vias + [scenario.goal]
    return poses


class JointLimits:
    def __init__(self, names, lower, upper, velocity, acceleration, acceleration_source):
        self.names = names
        self.lower = np.array(lower, float)
        self.upper = np.array(upper, float)
        self.velocity = np.array(velocity, float)
        self.acceleration = np.array(acceleration, float)
        self.acceleration_source = acceleration_source


def read_joint_limits(urdf_path, limits_path=None, base_link="base_link", tip_link="tool0"):
    """Position and velocity limits of the revolute joints on the chain base_link -> tip_link, in
    chain order, from the URDF; acceleration limits from the limits YAML (acceleration_limits),
    else 2 x velocity (the robot model's placeholder, docs/scenarios.md)."""
    try:
        root = ElementTree.parse(urdf_path).getroot()
    except (OSError, ElementTree.ParseError) as error:
        raise PlotInputError(f"URDF '{urdf_path}': {error}") from None
    by_child = {}
    for joint in root.iter("joint"):
        child = joint.find("child")
        if child is not None:
            by_child[child.get("link")] = joint
    chain = []
    link = tip_link
    while link != base_link:
        joint = by_child.get(link)
        if joint is None:
            raise PlotInputError(f"URDF '{urdf_path}': no chain from '{base_link}' to '{tip_link}'")
        chain.append(joint)
        link = joint.find("parent").get("link")
    chain.reverse()
    names, lower, upper, velocity = [], [], [], []
    for joint in chain:
        if joint.get("type") not in ("revolute", "continuous"):
            continue
        limit = joint.find("limit")
        names.append(joint.get("name"))
        if limit is None or joint.get("type") == "continuous":
            lower.append(-math.inf)
            upper.append(math.inf)
        else:
            lower.append(float(limit.get("lower", "-inf")))
            upper.append(float(limit.get("upper", "inf")))
        velocity.append(float(limit.get("velocity", "inf")) if limit is not None else math.inf)
    if len(names) != JOINTS:
        raise PlotInputError(f"URDF '{urdf_path}': {len(names)} revolute joints on the chain, "
                             f"expected {JOINTS}")
    acceleration, source = [2.0 * v for v in velocity], "2 x velocity limit (no limits file)"
    if limits_path:
        try:
            with open(limits_path) as handle:
                values = (yaml.safe_load(handle) or {}).get("acceleration_limits")
        except (OSError, yaml.YAMLError) as error:
            raise PlotInputError(f"limits '{limits_path}': {error}") from None
        if not isinstance(values, list) or len(values) != JOINTS:
            raise PlotInputError(f"limits '{limits_path}': acceleration_limits must list "
                                 f"{JOINTS} numbers")
        acceleration, source = [float(v) for v in values], os.path.basename(limits_path)
    return JointLimits(names, lower, upper, velocity, acceleration, source)


# ---------------------------------------------------------------------------------------------
# Drawing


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


def convex_hull(points):
    """Andrew's monotone chain on (n, 2) points; counter-clockwise hull vertices."""
    pts = sorted(set(map(tuple, np.round(points, 12))))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def draw_obstacles_2d(ax, obstacles, axes_indices, with_labels=True):
    """Filled outlines of the obstacles' projections onto the plane of axes_indices (e.g. (0, 1)
    for the top view x-y)."""
    for i, obstacle in enumerate(obstacles):
        hull = convex_hull(obstacle.outline_points()[:, list(axes_indices)])
        colour = obstacle_colour(i)
        ax.fill(hull[:, 0], hull[:, 1], facecolor=colour, alpha=0.3, edgecolor=colour,
                linewidth=1.5, hatch="//", label=obstacle.description() if with_labels else None)


def tool_axis(orientation_wxyz):
    """The tool's approach direction (its z axis) in the base frame."""
    return rotation_matrix(orientation_wxyz)[:, 2]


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


def path_points(trajectory):
    return np.column_stack([trajectory["x"], trajectory["y"], trajectory["z"]])


def times_at_poses(trajectory, poses):
    """For each pose with a position, the row time where the tool passes closest to it."""
    points = path_points(trajectory)
    times = []
    for pose in poses:
        if pose.position is None:
            continue
        i = int(np.argmin(np.linalg.norm(points - pose.position, axis=1)))
        times.append((pose, trajectory["t"][i], i))
    return times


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


def format_number(value, digits=4):
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return f"{value:.{digits}g}"
    return str(value)


# ---------------------------------------------------------------------------------------------
# Summary of a result (comparison table, titles)

# Each entry: (key, column title, dotted paths in result.json tried in order). The names are
# those of services/cli/result_files.cpp; the cost block is `trajswarm evaluate`'s breakdown.
SUMMARY_FIELDS = [
    ("cost", "final cost", ("cost.total",)),
    ("feasible", "feasible", ("feasible", "cost.feasible")),
    ("execution_time", "execution time, optimisation (s)",
     ("execution_time_s", "cost.criteria.execution_time_s")),
    ("exported_duration", "execution time, exported (s)", ("trajectory.exported_duration_s",)),
    ("joint_distance", "joint distance (rad)", ("cost.criteria.joint_distance_rad",)),
    ("cartesian_length", "Cartesian length (m)", ("cost.criteria.cartesian_length_m",)),
    ("min_manipulability", "min manipulability", ("min_manipulability",
                                                  "cost.min_manipulability")),
    ("min_clearance", "min clearance, optimisation (m)",
     ("min_clearance_m", "cost.min_clearance_m")),
    ("certified_clearance", "min clearance, certified (m)", ("certified_min_clearance_m",)),
    ("evaluations", "evaluations", ("evaluations",)),
    ("first_feasible", "evaluations to first feasible", ("evaluations_to_first_feasible",)),
    ("wall_time", "wall time (s)", ("wall_seconds",)),
]
FLOAT_FIELDS = ("cost", "execution_time", "exported_duration", "joint_distance",
                "cartesian_length", "min_manipulability", "min_clearance", "certified_clearance",
                "wall_time")


def summarise(result, result_dir, trajectory=None):
    """{key: value} for SUMMARY_FIELDS (None when absent), plus 'algorithm', 'seed' and 'scenario'.
    The exported duration falls back to the trajectory's last row time."""
    summary = {key: lookup(result, *paths) for key, _, paths in SUMMARY_FIELDS}
    if summary["exported_duration"] is None and trajectory is not None:
        summary["exported_duration"] = float(trajectory["t"][-1])
    for key in FLOAT_FIELDS:
        value = summary[key]
        numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
        summary[key] = float(value) if numeric else None
    # null (or a negative count) means that no candidate was feasible.
    first = summary["first_feasible"]
    if ("evaluations_to_first_feasible" in result and first is None) or (
            isinstance(first, (int, float)) and first < 0):
        summary["first_feasible"] = "never"
    summary["algorithm"] = algorithm_name(result, result_dir)
    summary["seed"] = lookup(result, "seed")
    summary["scenario"] = scenario_name(result)
    return summary


# ---------------------------------------------------------------------------------------------
# The arm: forward kinematics from the URDF, collision spheres, distances to obstacles


def rpy_matrix(roll, pitch, yaw):
    """URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle_matrix(axis, angle):
    x, y, z = axis
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array([[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                     [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                     [t * x * z - s * y, t * y * z + s * x, t * z * z + c]])


def _origin(element):
    """(rotation, translation) of a URDF <origin> child of element (identity when absent)."""
    origin = element.find("origin") if element is not None else None
    xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
    rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
    return rpy_matrix(*rpy), np.array(xyz, float)


class ArmGeometry:
    """The serial chain base_link -> tip_link of a URDF, with the <sphere> collision elements of
    every link on it (the shapes the cost uses, docs/cost.md). fk(q) places them."""

    def __init__(self, urdf_path, base_link="base_link", tip_link="tool0"):
        try:
            root = ElementTree.parse(urdf_path).getroot()
        except (OSError, ElementTree.ParseError) as error:
            raise PlotInputError(f"URDF '{urdf_path}': {error}") from None
        by_child = {j.find("child").get("link"): j for j in root.iter("joint")
                    if j.find("child") is not None}
        links = {link.get("name"): link for link in root.iter("link")}
        chain, link = [], tip_link
        while link != base_link:
            joint = by_child.get(link)
            if joint is None:
                raise PlotInputError(f"URDF '{urdf_path}': no chain from '{base_link}' to "
                                     f"'{tip_link}'")
            chain.append(joint)
            link = joint.find("parent").get("link")
        chain.reverse()
        # Each step: fixed origin, then (for a revolute joint) a rotation about its axis.
        self.steps = []
        self.spheres = []  # (step index: -1 for the base link, local centre, radius, link name)
        self._add_spheres(links.get(base_link), -1, base_link)
        for k, joint in enumerate(chain):
            rotation, translation = _origin(joint)
            axis = None
            if joint.get("type") in ("revolute", "continuous"):
                a = joint.find("axis")
                axis = np.array([float(v) for v in (a.get("xyz") if a is not None else "1 0 0")
                                 .split()])
                axis = axis / np.linalg.norm(axis)
            self.steps.append((rotation, translation, axis, joint.get("name")))
            self._add_spheres(links.get(joint.find("child").get("link")), k,
                              joint.find("child").get("link"))
        self.joint_names = [name for _, _, axis, name in self.steps if axis is not None]
        if len(self.joint_names) != JOINTS:
            raise PlotInputError(f"URDF '{urdf_path}': {len(self.joint_names)} movable joints on "
                                 f"the chain, expected {JOINTS}")
        self.radii = np.array([r for _, _, r, _ in self.spheres])

    def _add_spheres(self, link, step, name):
        if link is None:
            return
        for collision in link.iter("collision"):
            sphere = collision.find("geometry/sphere")
            if sphere is None:
                continue
            rotation, translation = _origin(collision)
            self.spheres.append((step, translation, float(sphere.get("radius")), name))

    def fk(self, q):
        """{'frames': [(R, p)] after each step, 'joints': (n+1, 3) positions of the base and of
        every step's origin, 'spheres': (m, 3) centres, 'flange': (R, p)} for joint vector q."""
        R, p = np.eye(3), np.zeros(3)
        frames, origins = [], [p.copy()]
        qi = iter(q)
        for rotation, translation, axis, _ in self.steps:
            p = p + R @ translation
            R = R @ rotation
            if axis is not None:
                R = R @ axis_angle_matrix(axis, float(next(qi)))
            frames.append((R.copy(), p.copy()))
            origins.append(p.copy())
        centres = []
        for step, local, _, _ in self.spheres:
            Rs, ps = (np.eye(3), np.zeros(3)) if step < 0 else frames[step]
            centres.append(ps + Rs @ local)
        return {"frames": frames, "joints": np.array(origins), "spheres": np.array(centres),
                "flange": frames[-1]}


def joints_at(trajectory, row):
    return np.array([trajectory[f"q{j}"][row] for j in range(1, JOINTS + 1)])


def obstacle_closest_point(obstacle, point):
    """The point of the obstacle (a solid) closest to `point`, and the signed distance from
    `point` to its surface (negative inside)."""
    local = obstacle.rotation.T @ (point - obstacle.position)
    if obstacle.shape == "sphere":
        n = np.linalg.norm(local)
        direction = local / n if n > 1e-12 else np.array([0, 0, 1.0])
        closest = direction * obstacle.radius
        distance = n - obstacle.radius
    elif obstacle.shape == "box":
        h = obstacle.size / 2
        closest = np.clip(local, -h, h)
        distance = np.linalg.norm(local - closest)
        if distance == 0.0:  # inside: the nearest face
            gaps = h - np.abs(local)
            axis = int(np.argmin(gaps))
            closest = local.copy()
            closest[axis] = math.copysign(h[axis], local[axis])
            distance = -gaps[axis]
    else:  # cylinder about local z
        radial = np.hypot(local[0], local[1])
        half = obstacle.length / 2
        scale = min(1.0, obstacle.radius / radial) if radial > 1e-12 else 0.0
        closest = np.array([local[0] * scale, local[1] * scale, np.clip(local[2], -half, half)])
        distance = np.linalg.norm(local - closest)
        if distance == 0.0:  # inside: the nearer of the side and the caps
            side, cap = obstacle.radius - radial, half - abs(local[2])
            closest = local.copy()
            if side < cap:
                direction = local[:2] / radial if radial > 1e-12 else np.array([1.0, 0.0])
                closest[:2] = direction * obstacle.radius
                distance = -side
            else:
                closest[2] = math.copysign(half, local[2])
                distance = -cap
    return obstacle.to_world(closest.reshape(1, 3))[0], float(distance)


def closest_approach(arm, trajectory, obstacles):
    """Over every trajectory row, every collision sphere and every obstacle, the smallest
    clearance (surface to surface, negative when they overlap). A dict with row, t, sphere index,
    link, obstacle name, clearance and the closest pair (point on the sphere, point on the
    obstacle), or None without obstacles."""
    if not obstacles:
        return None
    best = None
    rows = len(trajectory["t"])
    for row in range(rows):
        centres = arm.fk(joints_at(trajectory, row))["spheres"]
        for k, centre in enumerate(centres):
            for obstacle in obstacles:
                point, distance = obstacle_closest_point(obstacle, centre)
                clearance = distance - arm.radii[k]
                if best is None or clearance < best["clearance"]:
                    best = {"row": row, "t": float(trajectory["t"][row]), "sphere": k,
                            "link": arm.spheres[k][3], "obstacle": obstacle.name,
                            "clearance": float(clearance), "centre": centre,
                            "obstacle_point": point}
    direction = best["obstacle_point"] - best["centre"]
    n = np.linalg.norm(direction)
    sign = 1.0 if best["clearance"] + arm.radii[best["sphere"]] >= 0 else -1.0
    unit = sign * direction / n if n > 1e-12 else np.array([0, 0, 1.0])
    best["sphere_point"] = best["centre"] + unit * arm.radii[best["sphere"]]
    return best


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


def arm_points(arm, trajectory, rows):
    """Every sphere's extreme points at the given rows, so that views can be fitted to the arm."""
    chunks = []
    for row in rows:
        placed = arm.fk(joints_at(trajectory, row))
        for centre, radius in zip(placed["spheres"], arm.radii):
            chunks.append(centre + radius * np.vstack([np.eye(3), -np.eye(3)]))
        chunks.append(placed["joints"])
    return np.vstack(chunks)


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


def central_difference(values, t):
    """d values / dt: central differences inside, one-sided at the ends (numpy.gradient)."""
    return np.gradient(np.asarray(values, float), np.asarray(t, float), axis=0)


def tool_speed(trajectory):
    """|d(x, y, z)/dt| of the tool, m/s, by central differences of trajectory.csv's positions."""
    xyz = path_points(trajectory)
    return np.linalg.norm(central_difference(xyz, trajectory["t"]), axis=1)


def joint_jerk(trajectory):
    """(rows, 6) d(qdd)/dt, rad/s^3, by central differences of trajectory.csv's accelerations."""
    qdd = np.column_stack([trajectory[f"qdd{j}"] for j in range(1, JOINTS + 1)])
    return central_difference(qdd, trajectory["t"])
