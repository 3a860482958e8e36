"""A result in a few numbers: the fields of the comparison table and the plot titles."""

import math

import numpy as np

from .inputs import algorithm_name, lookup, scenario_name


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
