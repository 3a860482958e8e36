"""What the plots need from a scenario file: its obstacles (and distances to them), its imposed
poses and its robot files."""

import math
import os

import numpy as np
import yaml

from .geometry import rotation_matrix, unit_quaternion
from .inputs import PlotInputError
from .limits import read_joint_limits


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
