"""The joint limits a trajectory is drawn against: those result.json records (the limits the
planner used), else read again from the scenario's robot files (URDF and limits YAML)."""

import math
import os

import numpy as np
import yaml

from .inputs import JOINTS, PlotInputError
from .urdf import read_chain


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
    else 2 x velocity (the robot model's placeholder, docs/scenarios.md). The fallback of
    joint_limits_of for a result.json that does not carry the limits it was planned with."""
    _, chain = read_chain(urdf_path, base_link, tip_link)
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


# result.json's block of the limits the plan was made with (names in chain order, radians):
#   "joint_limits": {"names": [...], "lower_rad": [...], "upper_rad": [...],
#                    "velocity_rad_s": [...], "acceleration_rad_s2": [...],
#                    "acceleration_source": "kr15_limits.yaml"}
# null for an unbounded limit (a continuous joint).
RESULT_LIMITS_KEY = "joint_limits"


def limits_from_result(result):
    """JointLimits from result.json's joint_limits block, or None when the result has none."""
    block = result.get(RESULT_LIMITS_KEY)
    if block is None:
        return None

    def numbers(key, unbounded):
        values = block[key]
        if not isinstance(values, list) or len(values) != JOINTS:
            raise PlotInputError(f"result.json: {RESULT_LIMITS_KEY}.{key} must list {JOINTS} "
                                 "numbers")
        return [unbounded if v is None else float(v) for v in values]

    try:
        names = [str(name) for name in block["names"]]
        limits = JointLimits(names, numbers("lower_rad", -math.inf),
                             numbers("upper_rad", math.inf),
                             numbers("velocity_rad_s", math.inf),
                             numbers("acceleration_rad_s2", math.inf),
                             str(block.get("acceleration_source", "result.json")))
    except (KeyError, TypeError, ValueError) as error:
        raise PlotInputError(f"result.json: malformed {RESULT_LIMITS_KEY} ({error})") from None
    if len(names) != JOINTS:
        raise PlotInputError(f"result.json: {RESULT_LIMITS_KEY}.names must list {JOINTS} joints")
    return limits


def joint_limits_of(result, scenario):
    """The limits to draw a result against: result.json's own when it records them, else those of
    the scenario's robot files (ScenarioInfo.joint_limits), else None."""
    recorded = limits_from_result(result)
    if recorded is not None:
        return recorded
    return scenario.joint_limits() if scenario is not None else None
