#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm export --result DIR --format krl|ros|csv [--out DIR] [--force] ...`: takes a planned
// trajectory to a robot. krl: a KUKA KRL program (<name>.src, <name>.dat), axis positions A1-A6 in
// degrees in a time-based PTP spline (docs/export.md); ros: a trajectory_msgs/JointTrajectory as
// YAML; csv: a copy of trajectory.csv. Refuses a result whose result.json says "feasible": false
// unless --force.
void add_export_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
