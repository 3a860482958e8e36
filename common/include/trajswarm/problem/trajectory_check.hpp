#pragma once
// The verdict on an exported trajectory, taken from its rows alone: what a robot that executes
// the file would do. `feasible` in result.json, the CLI's exit status and PlanSummary is this
// verdict, never the optimiser's sampled cost.
//
// A trajectory is feasible when
//  * every row's joints are within the position limits, and its velocities and accelerations
//    within the velocity and acceleration limits;
//  * consecutive rows are continuous: no joint moves further than its velocity limit allows over
//    one row period (with 50% slack for the motion between rows), which rules out 2*pi jumps;
//  * the dense path behind the rows was reachable (IK on the start branch at every sample);
//  * it passes every imposed pose: start and goal at the first and last rows, each via at some
//    point between rows, within the position and orientation tolerances (1 mm, 0.01 rad);
//  * it is collision-free at every row and between consecutive rows, moving in a straight line
//    in joint space. Between rows a sphere's centre travels at most
//    L = sum_j |dq_j| R_js, R_js a configuration-independent bound on its distance from joint
//    j's axis (the sum of the link offsets in between), and its signed distance f to a convex
//    obstacle is 1-Lipschitz, so along the segment f >= (f_a + f_b - L) / 2. A segment where that
//    bound is not positive for some pair is bisected (forward kinematics at the midpoint) until
//    it is, a colliding configuration is found, or the depth limit is reached (uncertified);
//  * with the scenario's `enforce_torque_limits: true`, every row's joint torques (inverse
//    dynamics with the tool's payload) are within the torque limits. A row where gravity alone
//    exceeds a limit is named as such: no time scaling can help there.
#include <limits>
#include <string>
#include <vector>

#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm {

struct TrajectoryRow;

struct TrajectoryCheckOptions {
    double position_tolerance = 1e-3;     // m, imposed poses
    double orientation_tolerance = 0.01;  // rad, imposed poses
    double limit_tolerance = 1e-9;        // rad (positions) and relative (velocity, acceleration)
    double continuity_slack = 1.5;        // max |dq_j| per row over vmax_j / rate
    int max_bisections = 20;              // depth limit of the swept-bound bisection
};

struct ImposedPoseMatch {
    std::string name;
    double time = 0.0;               // s, where the rows pass closest to the pose's position
    double position_error = 0.0;     // m
    double orientation_error = 0.0;  // rad, at that point
};

struct TrajectoryVerdict {
    bool feasible = false;
    std::vector<std::string> reasons;  // why not, one sentence each; empty when feasible

    int rows_outside_position_limits = 0;
    double max_position_limit_excess = 0.0;  // rad beyond the nearest limit, over rows and joints
    double max_velocity_ratio = 0.0;         // |qd_j| / vmax_j over rows
    double max_acceleration_ratio = 0.0;     // |qdd_j| / amax_j over rows
    double max_step_ratio = 0.0;             // |q_j(i+1) - q_j(i)| rate / vmax_j over rows
    bool path_reachable = false;
    std::vector<ImposedPoseMatch> imposed;

    // Collision (closed-form distances, allowed contacts excepted; +inf without obstacles).
    double min_row_clearance = std::numeric_limits<double>::infinity();    // m, at rows
    double min_swept_clearance = std::numeric_limits<double>::infinity();  // m, lower bound
    int clearance_row = -1;  // the row attaining min_row_clearance
    std::string clearance_link, clearance_obstacle;
    int colliding_rows = 0;        // rows (or bisection points) with a penetration
    int uncertified_segments = 0;  // row segments not shown clear at the depth limit
    int bisected_segments = 0;     // row segments the bound alone did not certify

    // Torques (only when the scenario enforces torque limits; torque_time_scale.hpp).
    bool torque_checked = false;
    double max_torque_ratio = 0.0;    // |tau_j| / limit_j over rows and joints
    int rows_over_torque_limits = 0;  // rows where some |tau_j| exceeds its limit
    int static_torque_rows = 0;       // of those, rows where gravity alone exceeds a limit
};

// Checks rows sampled at rate_hz (row i at t = i / rate_hz) against the model's robot, limits,
// imposed poses and obstacles. path_reachable: whether the dense path behind the rows was
// reachable (the rows alone cannot tell a held joint from a planned one). Allocates.
TrajectoryVerdict check_trajectory(const CostModel& model, const std::vector<TrajectoryRow>& rows,
                                   double rate_hz, bool path_reachable,
                                   const TrajectoryCheckOptions& options = {});

}  // namespace trajswarm
