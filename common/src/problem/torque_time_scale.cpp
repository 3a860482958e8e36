#include "trajswarm/problem/torque_time_scale.hpp"

#include <algorithm>
#include <cmath>

namespace trajswarm {

TorqueScaleDemand torque_scale_demand(const DynamicsModel& model, const double* q, const double* qd,
                                      const double* qdd, DynamicsData& data) {
    // Gravity first: compute_gravity runs the RNEA through data.tau.
    compute_gravity(model, q, data);
    inverse_dynamics(model, q, qd, qdd, data);
    const std::vector<double>& limits = model.torque_limits();
    TorqueScaleDemand demand;
    for (int j = 0; j < model.dof(); ++j) {
        const double limit = limits[static_cast<std::size_t>(j)];
        const double tau = data.tau(j);
        const double g = data.gravity_torque(j);
        const double ratio = std::abs(tau) / limit;
        if (ratio > demand.peak_ratio || demand.peak_joint < 0) {
            demand.peak_ratio = ratio;
            demand.peak_joint = j;
        }
        if (!(std::abs(g) < limit)) {
            if (demand.static_joint < 0) {
                demand.static_joint = j;
                demand.static_torque = g;
            }
            continue;
        }
        const double d = tau - g;
        const double needed = d > 0 ? d / (limit - g) : -d / (limit + g);
        demand.time_scale_squared = std::max(demand.time_scale_squared, needed);
    }
    return demand;
}

PathTorqueScale path_torque_scale(const DynamicsModel& model,
                                  const TimeParameterizationWorkspace& timing, DynamicsData& data) {
    PathTorqueScale out;
    double scale_squared = 1.0;
    for (int k = 0; k < timing.n_samples(); ++k) {
        const TorqueScaleDemand demand = torque_scale_demand(
            model, timing.positions().col(k).data(), timing.velocities().col(k).data(),
            timing.accelerations().col(k).data(), data);
        scale_squared = std::max(scale_squared, demand.time_scale_squared);
        out.static_samples += demand.static_joint >= 0;
    }
    out.time_scale = std::sqrt(scale_squared);
    return out;
}

}  // namespace trajswarm
