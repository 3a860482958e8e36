"""The arm: forward kinematics of the URDF chain, its collision spheres, and the closest approach
of those spheres to the obstacles along a trajectory."""

import numpy as np

from .geometry import axis_angle_matrix
from .inputs import JOINTS, PlotInputError
from .scenario import obstacle_closest_point
from .urdf import origin_of, read_chain


class ArmGeometry:
    """The serial chain base_link -> tip_link of a URDF, with the <sphere> collision elements of
    every link on it (the shapes the cost uses, docs/cost.md). fk(q) places them."""

    def __init__(self, urdf_path, base_link="base_link", tip_link="tool0"):
        root, chain = read_chain(urdf_path, base_link, tip_link)
        links = {link.get("name"): link for link in root.iter("link")}
        # Each step: fixed origin, then (for a revolute joint) a rotation about its axis.
        self.steps = []
        self.spheres = []  # (step index: -1 for the base link, local centre, radius, link name)
        self._add_spheres(links.get(base_link), -1, base_link)
        for k, joint in enumerate(chain):
            rotation, translation = origin_of(joint)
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
            rotation, translation = origin_of(collision)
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


def arm_points(arm, trajectory, rows):
    """Every sphere's extreme points at the given rows, so that views can be fitted to the arm."""
    chunks = []
    for row in rows:
        placed = arm.fk(joints_at(trajectory, row))
        for centre, radius in zip(placed["spheres"], arm.radii):
            chunks.append(centre + radius * np.vstack([np.eye(3), -np.eye(3)]))
        chunks.append(placed["joints"])
    return np.vstack(chunks)
