#pragma once
// The joint torques a sampled trajectory asks for, tau = M(q) qdd + C(q, qd) qd + g(q) per row
// (inverse dynamics, dynamics.hpp), and their peaks relative to the robot's torque limits. For the
// plan's result files: a torque CSV and the peak ratios. Not a hot path: allocates freely.
#include <array>
#include <ostream>
#include <vector>

#include "trajswarm/problem/trajectory_export.hpp"
#include "trajswarm/robot/dynamics.hpp"

namespace trajswarm {

struct TrajectoryTorques {
    std::vector<std::array<double, 6>> tau;  // N m, one per row
    std::array<double, 6> peak_abs{};        // max over rows of |tau_j| (N m)
    std::array<double, 6> peak_ratio{};      // peak_abs_j / torque limit_j
    double max_ratio = 0.0;                  // max over joints of peak_ratio
    int max_ratio_joint = -1;                // 0-based joint attaining it (-1 without rows)
    double max_ratio_time = 0.0;             // row time where it is attained (s)
    bool within_limits = true;               // max_ratio <= 1
};

// Requires a 6-joint model with torque limits on every joint (`torque_limits:` in the limits
// file) and finite rows; throws Error otherwise.
TrajectoryTorques trajectory_torques(const DynamicsModel& model,
                                     const std::vector<TrajectoryRow>& rows);

// "t", "tau1".."tau6": header, then one line per row, 17 significant digits.
void write_torque_csv(std::ostream& out, const std::vector<TrajectoryRow>& rows,
                      const TrajectoryTorques& torques);

}  // namespace trajswarm
