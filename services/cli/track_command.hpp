#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace trajswarm::cli {

// `trajswarm track --result DIR [--tune ga] ...`: simulates computed-torque tracking of
// DIR/trajectory.csv (model mismatch, sensor noise, torque saturation) and writes
// DIR/tracking.csv and DIR/tracking.json. See docs/dynamics.md.
void add_track_command(CLI::App& app, std::function<int()>& action);

}  // namespace trajswarm::cli
