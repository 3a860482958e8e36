#pragma once
// Torque as a feasibility condition (a scenario's `enforce_torque_limits: true`, docs/dynamics.md).
// Slowing a motion uniformly, q(t) -> q(t / lambda), divides qd by lambda and qdd by lambda^2, so
// the inverse dynamics tau = M(q) qdd + C(q, qd) qd + g(q) of every state becomes
// g(q) + (tau - g(q)) / lambda^2: the dynamic part shrinks, gravity does not. Where |g_j| >=
// limit_j no time scaling helps (a static excess); elsewhere joint j stays within +-limit_j from
//   lambda^2 >= d / (limit_j - g_j)  for d = tau_j - g_j > 0,
//   lambda^2 >= -d / (limit_j + g_j) for d < 0.
// Allocation-free with a DynamicsData workspace (the cost calls it per sample).
#include "trajswarm/path/time_parameterization.hpp"
#include "trajswarm/robot/dynamics.hpp"

namespace trajswarm {

struct TorqueScaleDemand {
    // The smallest lambda^2 (>= 1) that brings every joint without a static excess within its
    // limit, for the state as given (qd and qdd at the current timing).
    double time_scale_squared = 1.0;
    int static_joint = -1;       // first joint whose gravity torque alone reaches its limit
    double static_torque = 0.0;  // g of that joint (N m)
    double peak_ratio = 0.0;     // max over joints of |tau_j| / limit_j at this state
    int peak_joint = -1;         // the joint attaining it
};

// One state. The model must have torque limits on every joint (DynamicsModel::has_torque_limits).
TorqueScaleDemand torque_scale_demand(const DynamicsModel& model, const double* q, const double* qd,
                                      const double* qdd, DynamicsData& data);

struct PathTorqueScale {
    double time_scale = 1.0;  // lambda >= 1 over the samples without a static excess
    int static_samples = 0;   // samples where gravity alone exceeds some joint's limit
};

// Over the samples of a timed path (timing's positions, velocities and accelerations).
PathTorqueScale path_torque_scale(const DynamicsModel& model,
                                  const TimeParameterizationWorkspace& timing, DynamicsData& data);

}  // namespace trajswarm
