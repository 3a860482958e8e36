#include "trajswarm/problem/trajectory_torques.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

TrajectoryTorques trajectory_torques(const DynamicsModel& model,
                                     const std::vector<TrajectoryRow>& rows) {
    if (model.dof() != 6)
        throw Error("trajectory torques: the rows have 6 joints, the model " +
                    std::to_string(model.dof()));
    if (!model.has_torque_limits())
        throw Error(
            "trajectory torques: the robot has no torque limit on every joint "
            "(add `torque_limits: [...]` in N m to its limits file)");
    TrajectoryTorques out;
    out.tau.reserve(rows.size());
    DynamicsData data(model);
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const TrajectoryRow& row = rows[r];
        for (int j = 0; j < 6; ++j) {
            if (!std::isfinite(row.q[j]) || !std::isfinite(row.qd[j]) || !std::isfinite(row.qdd[j]))
                throw Error("trajectory torques: row " + std::to_string(r) + " is not finite");
        }
        inverse_dynamics(model, row.q.data(), row.qd.data(), row.qdd.data(), data);
        std::array<double, 6> tau{};
        for (int j = 0; j < 6; ++j) {
            tau[j] = data.tau(j);
            const double magnitude = std::abs(tau[j]);
            out.peak_abs[j] = std::max(out.peak_abs[j], magnitude);
            const double ratio = magnitude / model.torque_limits()[j];
            if (ratio > out.max_ratio || out.max_ratio_joint < 0) {
                out.max_ratio = ratio;
                out.max_ratio_joint = j;
                out.max_ratio_time = row.t;
            }
        }
        out.tau.push_back(tau);
    }
    for (int j = 0; j < 6; ++j)
        out.peak_ratio[j] = out.peak_abs[j] / model.torque_limits()[j];
    out.within_limits = out.max_ratio <= 1.0;
    return out;
}

void write_torque_csv(std::ostream& out, const std::vector<TrajectoryRow>& rows,
                      const TrajectoryTorques& torques) {
    out << "t,tau1,tau2,tau3,tau4,tau5,tau6\n";
    char line[512];
    for (std::size_t r = 0; r < rows.size() && r < torques.tau.size(); ++r) {
        const auto& t = torques.tau[r];
        std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", rows[r].t,
                      t[0], t[1], t[2], t[3], t[4], t[5]);
        out << line;
    }
}

}  // namespace trajswarm
