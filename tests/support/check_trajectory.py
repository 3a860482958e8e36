#!/usr/bin/python3
"""Independent check of a planned trajectory, as the robot would see it.

Reads a result directory (trajectory.csv, result.json) and the scenario it was planned on, and
checks the exported rows with nothing but the URDF, the limits file and the scenario text: its own
forward kinematics (URDF joint origins and axes, numpy), its own joint limits, its own closed-form
distances to the obstacles, its own bound for the motion between rows. It shares no code with the
planner, so a bug in the planner's kinematics, limits or collision code cannot hide here.

Checks (the meaning of "feasible" in docs/cost.md):
  limits      every row's q within the URDF limits; |qd| <= vmax, |qdd| <= amax (the columns);
              and the motion itself: |q(i+1) - q(i)| / dt <= 1.01 vmax (no jumps),
              |q(i+1) - 2 q(i) + q(i-1)| / dt^2 <= 1.10 amax
  poses       start at the first row, goal at the last, each via somewhere between rows (rows
              linearly interpolated in joint space), within 1 mm and 0.01 rad
  collision   every collision sphere (URDF <sphere> elements and the scenario's tool spheres)
              against every obstacle, allowed contacts excepted, at every row; between rows the
              sphere centre travels at most sum_j |dq_j| R_j (R_j: sum of the URDF offsets from
              joint j to the sphere), the distance is 1-Lipschitz, so a segment is clear when
              d_a + d_b > that travel; otherwise it is bisected (FK at the midpoint) to depth 14.

Usage: check_trajectory.py SCENARIO.yaml RESULT_DIR [--json]
Exit status: 0 when the result's "feasible" verdict is confirmed (or the result says infeasible),
1 when the result says feasible and a check fails, 2 on bad input.
"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import yaml

POSITION_TOL = 1e-3
ORIENTATION_TOL = 0.01
LIMIT_TOL = 1e-9
RATIO_TOL = 1e-6


def rot_rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def homogeneous(rotation, translation):
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def quat_to_rot(w, x, y, z):
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def origin_of(element):
    o = element.find("origin") if element is not None else None
    xyz = [0.0, 0.0, 0.0]
    rpy = [0.0, 0.0, 0.0]
    if o is not None:
        xyz = [float(v) for v in o.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in o.get("rpy", "0 0 0").split()]
    return homogeneous(rot_rpy(*rpy), xyz)


def axis_rotation(axis, angles):
    """Rotation matrices about a unit axis for an array of angles: (n, 3, 3)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    c = np.cos(angles)[:, None, None]
    s = np.sin(angles)[:, None, None]
    return np.eye(3)[None] * c + s * kx[None] + (1 - c) * np.outer(k, k)[None]


class Robot:
    """A serial chain from the URDF, with its collision spheres and any scenario tool."""

    def __init__(self, urdf_path, base, tip, tool):
        root = ET.parse(urdf_path).getroot()
        joints = {j.find("child").get("link"): j for j in root.findall("joint")}
        links = {l.get("name"): l for l in root.findall("link")}
        chain = []
        link = tip
        while link != base:
            joint = joints[link]
            chain.append(joint)
            link = joint.find("parent").get("link")
        chain.reverse()
        # Steps: (fixed transform, axis or None, child link name).
        self.steps = []
        self.names, self.lower, self.upper, self.vmax = [], [], [], []
        for joint in chain:
            axis = None
            if joint.get("type") in ("revolute", "continuous"):
                a = joint.find("axis")
                axis = [float(v) for v in (a.get("xyz") if a is not None else "1 0 0").split()]
                lim = joint.find("limit")
                self.names.append(joint.get("name"))
                self.lower.append(float(lim.get("lower")))
                self.upper.append(float(lim.get("upper")))
                self.vmax.append(float(lim.get("velocity")))
            elif joint.get("type") != "fixed":
                raise ValueError("unsupported joint type " + joint.get("type"))
            self.steps.append((origin_of(joint), axis, joint.find("child").get("link")))
        self.base, self.tip = base, tip
        # Spheres: (link name, centre in link frame, radius).
        self.spheres = []
        for name in [base] + [s[2] for s in self.steps]:
            for c in links[name].findall("collision"):
                g = c.find("geometry")
                sphere = g.find("sphere") if g is not None else None
                if sphere is not None:
                    self.spheres.append((name, origin_of(c)[:3, 3], float(sphere.get("radius"))))
        self.tcp = np.eye(4)
        if tool:
            tcp = tool["tcp"]
            q = tcp.get("orientation", [1, 0, 0, 0])
            self.tcp = homogeneous(quat_to_rot(*q), tcp["position"])
            name = tool.get("name", "tool")
            for s in tool["spheres"]:
                self.spheres.append((name, np.array(s["position"], float), float(s["radius"]), tip))
        self.lower, self.upper, self.vmax = map(np.array, (self.lower, self.upper, self.vmax))
        # Bound on each sphere's distance from each joint's axis: the URDF offsets in between.
        self.travel = np.zeros((len(self.spheres), len(self.names)))
        joint_steps = [k for k, step in enumerate(self.steps) if step[1] is not None]
        link_step = {step[2]: k for k, step in enumerate(self.steps)}
        link_step[base] = -1
        for s_index, sphere in enumerate(self.spheres):
            last = link_step[sphere[3] if len(sphere) > 3 else sphere[0]]
            own = np.linalg.norm(sphere[1])
            for j, k_joint in enumerate(joint_steps):
                if k_joint <= last:  # joint j moves this sphere
                    self.travel[s_index, j] = own + sum(
                        np.linalg.norm(self.steps[k][0][:3, 3]) for k in range(k_joint + 1, last + 1))

    def frames(self, q):
        """Link frames for configurations q (n, dof): dict link -> (n, 4, 4)."""
        n = q.shape[0]
        current = np.repeat(np.eye(4)[None], n, axis=0)
        frames = {self.base: current}
        j = 0
        for transform, axis, child in self.steps:
            current = current @ transform
            if axis is not None:
                motion = np.repeat(np.eye(4)[None], n, axis=0)
                motion[:, :3, :3] = axis_rotation(axis, q[:, j])
                current = current @ motion
                j += 1
            frames[child] = current
        return frames

    def tcp_poses(self, q):
        f = self.frames(q)[self.tip] @ self.tcp
        return f[:, :3, 3], f[:, :3, :3]

    def sphere_centres(self, q):
        """(n, spheres, 3) world centres."""
        f = self.frames(q)
        out = np.empty((q.shape[0], len(self.spheres), 3))
        for i, sphere in enumerate(self.spheres):
            link = sphere[3] if len(sphere) > 3 else sphere[0]
            c = np.append(sphere[1], 1.0)
            out[:, i, :] = (f[link] @ c)[:, :3]
        return out


class Obstacle:
    def __init__(self, spec):
        self.name = spec["name"]
        self.shape = spec["shape"]
        self.allowed = set(spec.get("allowed_contacts", []))
        self.position = np.array(spec["position"], float)
        q = spec.get("orientation", [1, 0, 0, 0])
        self.rotation = quat_to_rot(*q)
        if self.shape == "plane":
            n = np.array(spec["normal"], float)
            self.normal = n / np.linalg.norm(n)
        self.radius = float(spec.get("radius", 0))
        self.length = float(spec.get("length", 0))
        self.half = 0.5 * np.array(spec.get("size", [0, 0, 0]), float)

    def distance(self, centres, radius):
        """Signed distance of spheres (n, 3) of one radius to this obstacle (negative: inside)."""
        d = centres - self.position
        if self.shape == "plane":
            return d @ self.normal - radius
        if self.shape == "sphere":
            return np.linalg.norm(d, axis=1) - self.radius - radius
        local = d @ self.rotation  # rotation^T applied to each row
        if self.shape == "box":
            gap = np.abs(local) - self.half
            outside = np.linalg.norm(np.maximum(gap, 0), axis=1)
            inside = np.minimum(gap.max(axis=1), 0)
            return outside + inside - radius
        if self.shape == "cylinder":
            radial = np.hypot(local[:, 0], local[:, 1]) - self.radius
            axial = np.abs(local[:, 2]) - 0.5 * self.length
            outside = np.hypot(np.maximum(radial, 0), np.maximum(axial, 0))
            inside = np.minimum(np.maximum(radial, axial), 0)
            return outside + inside - radius
        raise ValueError("unknown shape " + self.shape)


def pair_distances(robot, obstacles, q):
    """(n, pairs) distances of the checked (sphere, obstacle) pairs, +inf for allowed contacts."""
    centres = robot.sphere_centres(q)
    columns = []
    for s, sphere in enumerate(robot.spheres):
        for o in obstacles:
            if sphere[0] in o.allowed:
                columns.append(np.full(q.shape[0], np.inf))
            else:
                columns.append(o.distance(centres[:, s, :], sphere[2]))
    return np.stack(columns, axis=1) if columns else np.zeros((q.shape[0], 0))


def rotation_angle(a, b):
    c = (np.trace(a.T @ b) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


def check(scenario_path, result_dir):
    with open(scenario_path) as f:
        sc = yaml.safe_load(f)
    folder = os.path.dirname(os.path.abspath(scenario_path))
    rob = sc["robot"]
    robot = Robot(os.path.join(folder, rob["urdf"]), rob.get("base_link", "base_link"),
                  rob.get("tip_link", "tool0"), sc.get("tool"))
    with open(os.path.join(folder, rob["limits"])) as f:
        amax = np.array(yaml.safe_load(f)["acceleration_limits"], float)
    obstacles = [Obstacle(o) for o in (sc.get("obstacles") or [])]
    with open(os.path.join(result_dir, "result.json")) as f:
        result = json.load(f)
    with open(os.path.join(result_dir, "trajectory.csv")) as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader])
    col = {name: i for i, name in enumerate(header)}
    dof = len(robot.names)
    t = data[:, col["t"]]
    q = data[:, [col["q%d" % (j + 1)] for j in range(dof)]]
    qd = data[:, [col["qd%d" % (j + 1)] for j in range(dof)]]
    qdd = data[:, [col["qdd%d" % (j + 1)] for j in range(dof)]]
    failures = []
    report = {"rows": len(t)}

    # Limits and the motion between rows.
    below = (robot.lower - LIMIT_TOL - q).max()
    above = (q - robot.upper - LIMIT_TOL).max()
    report["position_limit_excess_rad"] = float(max(below, above, 0.0))
    if below > 0 or above > 0:
        failures.append("rows outside the position limits by up to %.4g rad" % max(below, above))
    vr = (np.abs(qd) / robot.vmax).max()
    ar = (np.abs(qdd) / amax).max()
    report["velocity_ratio"], report["acceleration_ratio"] = float(vr), float(ar)
    if vr > 1 + RATIO_TOL:
        failures.append("velocity column at %.4f x the limit" % vr)
    if ar > 1 + RATIO_TOL:
        failures.append("acceleration column at %.4f x the limit" % ar)
    dt = np.diff(t)
    if len(t) > 1:
        step = (np.abs(np.diff(q, axis=0)) / dt[:, None] / robot.vmax).max()
        report["step_velocity_ratio"] = float(step)
        if step > 1.01:
            failures.append("the rows move %.3f x the velocity limit between two rows" % step)
    if len(t) > 2:
        h = dt.mean()
        second = (np.abs(q[2:] - 2 * q[1:-1] + q[:-2]) / (h * h) / amax).max()
        report["second_difference_ratio"] = float(second)
        if second > 1.10:
            failures.append("the rows accelerate at %.3f x the limit" % second)

    # Imposed poses.
    positions, rotations = robot.tcp_poses(q)
    imposed = []
    start = sc["start"]
    if "joints" in start:
        p, r = robot.tcp_poses(np.array([start["joints"]], float))
        imposed.append(("start", p[0], r[0]))
    else:
        imposed.append(("start", np.array(start["position"], float), quat_to_rot(*start["orientation"])))
    for via in sc.get("vias") or []:
        imposed.append((via["name"], np.array(via["position"], float), quat_to_rot(*via["orientation"])))
    goal = sc["goal"]
    imposed.append(("goal", np.array(goal["position"], float), quat_to_rot(*goal["orientation"])))
    report["imposed"] = {}
    for index, (name, p, r) in enumerate(imposed):
        if index == 0 or index == len(imposed) - 1:
            i = 0 if index == 0 else len(t) - 1
            e_p = float(np.linalg.norm(positions[i] - p))
            e_r = rotation_angle(rotations[i], r)
        else:
            i = int(np.argmin(np.linalg.norm(positions - p, axis=1)))
            lo, hi = max(i - 1, 0), min(i + 1, len(t) - 1)
            w = np.linspace(0, 1, 201)[:, None]
            fine = np.vstack([q[lo] * (1 - w) + q[i] * w, q[i] * (1 - w) + q[hi] * w])
            fp, fr = robot.tcp_poses(fine)
            k = int(np.argmin(np.linalg.norm(fp - p, axis=1)))
            e_p = float(np.linalg.norm(fp[k] - p))
            e_r = rotation_angle(fr[k], r)
        report["imposed"][name] = {"position_error_m": e_p, "orientation_error_rad": e_r}
        if e_p > POSITION_TOL or e_r > ORIENTATION_TOL:
            failures.append("misses '%s' by %.3f mm / %.4f rad" % (name, 1e3 * e_p, e_r))

    # Collision at rows and between them.
    if obstacles:
        d = pair_distances(robot, obstacles, q)
        report["min_row_clearance_m"] = float(d.min())
        if d.min() < 0:
            failures.append("a row collides (%.4f m)" % d.min())
        travel = robot.travel  # (spheres, dof)
        n_obstacles = len(obstacles)
        radii = np.repeat(travel, n_obstacles, axis=0)  # (pairs, dof)
        moves = np.abs(np.diff(q, axis=0))  # (rows - 1, dof)
        bound = moves @ radii.T  # (rows - 1, pairs)
        slack = d[:-1] + d[1:] - bound
        bad = np.where((slack <= 0).any(axis=1))[0]
        uncertified, collided, lowest = 0, 0, float(d.min())
        for seg in bad:
            stack = [(q[seg], q[seg + 1], d[seg], d[seg + 1], 0)]
            while stack:
                a, b, da, db, depth = stack.pop()
                b_travel = np.abs(b - a) @ radii.T
                if (da + db - b_travel > 0).all():
                    lowest = min(lowest, float((0.5 * (da + db - b_travel)).min()))
                    continue
                if depth >= 14:
                    uncertified += 1
                    break
                m = 0.5 * (a + b)
                dm = pair_distances(robot, obstacles, m[None])[0]
                if dm.min() < 0:
                    collided += 1
                    break
                stack.append((a, m, da, dm, depth + 1))
                stack.append((m, b, dm, db, depth + 1))
        report["segments_bisected"] = int(len(bad))
        report["min_swept_clearance_bound_m"] = lowest
        if collided:
            failures.append("%d segment(s) between rows collide" % collided)
        if uncertified:
            failures.append("%d segment(s) between rows not shown clear" % uncertified)

    claimed = bool(result.get("feasible"))
    report["claimed_feasible"] = claimed
    report["failures"] = failures
    report["confirmed"] = not failures
    report["time_ratio"] = result.get("trajectory", {}).get("time_ratio")
    report["exported_duration_s"] = float(t[-1])
    report["cost_execution_time_s"] = result.get("execution_time_s")
    return report


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[-4], file=sys.stderr)
        return 2
    try:
        report = check(argv[1], argv[2])
    except (OSError, KeyError, ValueError) as e:
        print("check_trajectory: %s" % e, file=sys.stderr)
        return 2
    if "--json" in argv:
        print(json.dumps(report))
    else:
        state = "confirmed" if report["confirmed"] else "FAILED: " + "; ".join(report["failures"])
        print("%s: claimed %s, %s" % (argv[2], "feasible" if report["claimed_feasible"] else "infeasible", state))
    return 1 if report["claimed_feasible"] and not report["confirmed"] else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
