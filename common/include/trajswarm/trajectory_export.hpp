#pragma once
// The executable form of a planned path: the best decision vector re-sampled densely, certified
// against the obstacles with FCL, timed, and sampled at a fixed rate into rows that respect every
// joint velocity and acceleration limit. Not a hot path: allocates freely.
//
// Steps:
//  1. Dense samples: timing_refinement * density_factor * (samples - 1) + 1 points uniform in the
//     curve parameter; IK on the scenario's start branch, nearest the previous sample, exactly as
//     the cost does (an unreachable sample holds the previous configuration and is counted).
//     Every timing_refinement-th of them is a certificate sample: density_factor * (samples - 1)
//     + 1 points, so the optimisation's own samples are among them and the certified
//     configurations are exactly ones the timing passes through.
//  2. Certification: at every certificate sample, FCL's minimum signed distance between the
//     robot's collision spheres and the obstacles (fcl_min_clearance), independent of the cost's
//     own closed-form distances; also the minimum manipulability.
//  3. Timing: minimum-time parameterisation of all dense samples with
//     AccelerationCheck::kAtBothSegmentEnds. Why finer than the certificate: between samples the
//     quintic Hermite interpolant behind sample_at makes the acceleration oscillate by an amount
//     of first order in the sample spacing, amplified where the curve's parameter speed varies
//     fast (the time scale of step 4 on one optimised path: 1.36 with the timing on 631 samples,
//     1.18 on 1261, 1.15 on 2521, 1.07 on 5041; 1.005 is typical). The timing costs little.
//  4. Rows every 1 / rate_hz seconds from the timed path (sample_at of the timing workspace).
//     What excess remains is removed by slowing the motion uniformly, q(t) -> q(t / lambda) with
//     lambda >= 1 (velocities / lambda, accelerations / lambda^2). lambda is computed from the
//     rows themselves (largest ratio to the limits, times 1 + safety_margin), and rounded up so
//     that the duration is a whole number of row periods: the last row is the end of the path.
//     Changing lambda moves the rows along the path, so this repeats until every row is within
//     every limit (lambda only grows; it is bounded by the profile's supremum ratio).
//  5. Each row's tool pose is the forward kinematics of that row's joints (self-consistent file).
#include <array>
#include <cstddef>
#include <limits>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "trajswarm/nurbs.hpp"
#include "trajswarm/trajectory_cost.hpp"

namespace trajswarm {

struct ExportOptions {
    int density_factor = 10;      // certificate samples per optimisation sample interval
    int timing_refinement = 8;    // timing samples per certificate sample interval
    double rate_hz = 250.0;       // row rate
    double safety_margin = 1e-6;  // relative slack added when lambda has to grow
};

struct TrajectoryRow {
    double t = 0.0;  // s
    std::array<double, 6> q{}, qd{}, qdd{};
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // FK of q, m
    // FK of q, unit; first row w >= 0, then the sign continuous from row to row.
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// The FCL re-check of the dense path.
struct DenseCheck {
    int samples = 0;
    int unreachable_samples = 0;  // no IK solution on the start branch
    int joint_limit_samples = 0;  // a solution exists, but only outside the joint limits
    bool all_reachable = false;   // every timing sample (a superset) reachable within limits
    // FCL's minimum signed distance over the dense samples (+inf without obstacles) and where.
    double certified_min_clearance = std::numeric_limits<double>::infinity();
    int clearance_sample = -1;   // dense sample index, -1 without obstacles
    std::string clearance_link;  // link of the sphere attaining it
    std::string clearance_obstacle;
    double min_manipulability = std::numeric_limits<double>::infinity();
};

struct ExportedTrajectory {
    explicit ExportedTrajectory(NurbsCurve best_curve) : curve(std::move(best_curve)) {}

    NurbsCurve curve;  // the path of the exported decision vector
    DenseCheck dense;
    Eigen::MatrixXd dense_joints;   // 6 x dense.samples, the certificate samples
    int timing_samples = 0;         // (dense.samples - 1) * timing_refinement + 1
    int timing_failed_samples = 0;  // unreachable or out-of-limits timing samples
    double dense_duration = 0.0;    // minimum time of the timing samples (s)
    double time_scale = 1.0;        // lambda >= 1
    double duration = 0.0;          // of the rows: lambda * dense_duration (s)
    double rate_hz = 0.0;
    int scaling_rounds = 0;  // row samplings until every row was within the limits
    std::vector<TrajectoryRow> rows;
    // Largest |qd_j| / vmax_j and |qdd_j| / amax_j over rows and joints (<= 1).
    double max_velocity_ratio = 0.0;
    double max_acceleration_ratio = 0.0;
    bool rows_within_joint_limits = false;  // every row's q within the position limits
};

// Runs steps 1-5 for decision vector x (checked: Error on a wrong length, non-finite or
// out-of-bounds value, or bad options).
ExportedTrajectory export_trajectory(const CostModel& model, const std::vector<double>& x,
                                     const ExportOptions& options = {});

// "t", "q1".."q6", "qd1".."qd6", "qdd1".."qdd6", "x", "y", "z", "qw", "qx", "qy", "qz".
std::vector<std::string> trajectory_csv_columns();

// Header line, then one line per row; every number with 17 significant digits (round-trips).
void write_trajectory_csv(std::ostream& out, const ExportedTrajectory& trajectory);

}  // namespace trajswarm
