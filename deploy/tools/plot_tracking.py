#!/usr/bin/python3
"""Draws the plots of a computed-torque tracking run (`trajswarm track --result DIR`) as PNG
files: tracking_errors.png (the tracking error per joint against time, tuned and baseline gains)
and tracking_torques.png (the applied torque per joint against its limit). Reads DIR/tracking.csv,
DIR/tracking.json and, when the gains were tuned, DIR/tracking_baseline.csv. See docs/dynamics.md.

Usage: plot_tracking.py RESULT_DIR [--out DIR]
Exit codes: 0 on success, 2 on a missing or malformed input (message on stderr).
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

import trajswarm_plot as lib  # noqa: E402
from trajswarm_plot import plt  # noqa: E402

TRACKING_FILE = "tracking.csv"
BASELINE_FILE = "tracking_baseline.csv"
SUMMARY_FILE = "tracking.json"
TUNED_COLOUR = "#1f77b4"
BASELINE_COLOUR = "#ff7f0e"


def tracking_columns():
    names = ["t"]
    for prefix in ("q", "q_d", "e", "tau"):
        names += [f"{prefix}{j + 1}" for j in range(lib.JOINTS)]
    return names


def read_summary(result_dir):
    path = os.path.join(result_dir, SUMMARY_FILE)
    if not os.path.isfile(path):
        raise lib.PlotInputError(f"missing file '{path}' (run `trajswarm track --result DIR`)")
    try:
        with open(path) as handle:
            return json.load(handle)
    except (OSError, ValueError) as error:
        raise lib.PlotInputError(f"'{path}' is not valid JSON: {error}") from None


def torque_limits(summary):
    limits = lib.lookup(summary, "simulation.torque_limits_nm")
    try:
        limits = np.array(limits, dtype=float)
    except (TypeError, ValueError):
        raise lib.PlotInputError("tracking.json has no simulation.torque_limits_nm") from None
    if limits.shape != (lib.JOINTS,) or not np.all(limits > 0):
        raise lib.PlotInputError("tracking.json: simulation.torque_limits_nm must hold 6 positive "
                                 "values")
    return limits


def run_label(summary, key=None):
    part = summary if key is None else summary.get(key, {})
    name = "tuned" if key is None and summary.get("tuned") else "baseline"
    return (f"{name}: RMS {1e3 * part.get('rms_error_rad', float('nan')):.3g} mrad, "
            f"max {1e3 * part.get('max_error_rad', float('nan')):.3g} mrad, "
            f"peak torque {100 * part.get('max_torque_ratio', float('nan')):.0f}% of limit")


def title_of(summary, result_dir):
    s = summary.get("simulation", {})
    return (f"{os.path.basename(os.path.normpath(result_dir))}: payload "
            f"{s.get('payload_mass_kg', '?')} kg, model errors payload "
            f"{s.get('payload_error_percent', '?')}% / links {s.get('inertia_error_percent', '?')}%, "
            f"noise {s.get('noise_q_rad', '?')} rad")


def plot_per_joint(runs, draw_joint, ylabel, extra_legend, title, path):
    """2 x 3 subplots against time, one a joint, drawn by draw_joint(ax, j); the legend names
    the runs (label, colour, data, short name), then extra_legend's handles."""
    figure, axes = plt.subplots(2, 3, figsize=(16, 7.5), sharex=True)
    for j, ax in enumerate(axes.flat):
        draw_joint(ax, j)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if j >= 3:
            ax.set_xlabel("time (s)")
    legend = [Line2D([], [], color=colour, linewidth=1.5, label=label)
              for label, colour, _, _ in runs] + extra_legend
    figure.legend(handles=legend, loc="lower center", fontsize=9, ncol=len(legend))
    figure.suptitle(title)
    figure.tight_layout(rect=(0, 0.04, 1, 0.96))
    return lib.save(figure, path)


def plot_errors(runs, title, path):
    def draw_joint(ax, j):
        for label, colour, data, _ in runs:
            ax.plot(data["t"], 1e3 * data[f"e{j + 1}"], color=colour, linewidth=1.0, label=label)
        peaks = ", ".join(f"{short} {1e3 * np.abs(data[f'e{j + 1}']).max():.3g}"
                          for _, _, data, short in runs)
        ax.set_title(f"joint {j + 1}: peak |e| (mrad): {peaks}", fontsize=9.5)

    return plot_per_joint(runs, draw_joint, "error q_d - q (mrad)", [],
                          f"Tracking error per joint - {title}", path)


def plot_torques(runs, limits, title, path):
    def draw_joint(ax, j):
        for label, colour, data, _ in runs:
            ax.plot(data["t"], data[f"tau{j + 1}"], color=colour, linewidth=1.0, label=label)
        limit = limits[j]
        ax.axhline(limit, **lib.LIMIT_STYLE)
        ax.axhline(-limit, **lib.LIMIT_STYLE)
        ax.set_ylim(-1.12 * limit, 1.12 * limit)
        peaks = ", ".join(f"{short} {100 * np.abs(data[f'tau{j + 1}']).max() / limit:.0f}%"
                          for _, _, data, short in runs)
        ax.set_title(f"joint {j + 1}: limit ±{limit:.4g} N m, peak |tau|: {peaks} of it",
                     fontsize=9.5)

    return plot_per_joint(runs, draw_joint, "applied torque (N m)",
                          [Line2D([], [], **lib.LIMIT_STYLE, label="torque limit")],
                          f"Joint torques against their limits - {title}", path)


def plot_tracking(result_dir, out_dir=None):
    """Writes the tracking plots of result_dir into out_dir (default: result_dir)."""
    if not os.path.isdir(result_dir):
        raise lib.PlotInputError(f"'{result_dir}' is not a directory")
    out_dir = out_dir or result_dir
    os.makedirs(out_dir, exist_ok=True)
    summary = read_summary(result_dir)
    columns = tracking_columns()
    runs = [(run_label(summary), TUNED_COLOUR if summary.get("tuned") else BASELINE_COLOUR,
             lib.read_csv_columns(os.path.join(result_dir, TRACKING_FILE), columns),
             "tuned" if summary.get("tuned") else "baseline")]
    baseline = os.path.join(result_dir, BASELINE_FILE)
    if summary.get("tuned") and os.path.isfile(baseline):
        runs.append((run_label(summary, "baseline"), BASELINE_COLOUR,
                     lib.read_csv_columns(baseline, columns), "baseline"))
    title = title_of(summary, result_dir)
    return [plot_errors(runs, title, os.path.join(out_dir, "tracking_errors.png")),
            plot_torques(runs, torque_limits(summary), title,
                         os.path.join(out_dir, "tracking_torques.png"))]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("result_dir", help="result directory holding tracking.csv/json")
    parser.add_argument("--out", help="folder for the PNG files (default: the result directory)")
    args = parser.parse_args(argv)
    return lib.print_outputs("plot_tracking", lambda: plot_tracking(args.result_dir, args.out))


if __name__ == "__main__":
    sys.exit(main())
