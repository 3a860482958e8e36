"""What the plot tools read and how they fail on it: the three files of a result directory
(trajectory.csv, history.csv, result.json), dotted look-ups in result.json, the scenario file a
result names. A missing or malformed input raises PlotInputError (the tools exit 2)."""

import csv
import json
import math
import os

import numpy as np


TRAJECTORY_FILE = "trajectory.csv"

HISTORY_FILE = "history.csv"

RESULT_FILE = "result.json"

JOINTS = 6


class PlotInputError(Exception):
    """A missing or malformed input file; the tools print it and exit with code 2."""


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
    repository = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))))
    for candidate in (path, os.path.join(result_dir, path), os.path.join(repository, path)):
        if os.path.isfile(candidate):
            return candidate
    return None
