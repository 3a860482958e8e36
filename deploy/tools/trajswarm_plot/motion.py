"""Quantities along a trajectory: the tool's path and speed, the joints' jerk, when the tool
passes the imposed poses."""

import numpy as np

from .inputs import JOINTS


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
