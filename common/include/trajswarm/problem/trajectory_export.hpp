#pragma once
// The executable form of a planned path: the best decision vector re-sampled densely, certified,
// timed, sampled at a fixed rate into rows that respect every joint limit, and judged from those
// rows alone by check_trajectory (trajectory_check.hpp). Not a hot path: allocates freely.
//
// Steps:
//  1. The cost of x (its execution time is what the optimiser minimised).
//  2. Dense samples: timing_refinement * density_factor * (samples - 1) + 1 points uniform in the
//     curve parameter; IK on the scenario's start branch continuing the previous sample exactly
//     as the cost does (solve_continuous: a joint is never re-wrapped by 2*pi; an unreachable or
//     out-of-limits sample holds the previous configuration and is counted). Every
//     timing_refinement-th of them is a certificate sample: density_factor * (samples - 1) + 1
//     points, so the optimisation's own samples are among them.
//  3. Certification: at every certificate sample, FCL's minimum signed distance between the
//     robot's collision spheres and the obstacles (fcl_min_clearance, allowed contacts skipped),
//     independent of the cost's own closed-form distances; also the minimum manipulability. A
//     report: the verdict (step 7) is taken on the rows.
//  4. Timing: minimum-time parameterisation of all dense samples with
//     AccelerationCheck::kAtBothSegmentEnds. The cost times its N samples with the second-order
//     midpoint scheme (kCostAccelerationCheck), whose time agrees with this fine timing to about
//     1% on smooth paths: the exported duration is the optimised one (result.json reports the
//     ratio; a warning above kTimeRatioWarning).
//  5. Rows every 1 / rate_hz seconds from the timed path (sample_at of the timing workspace).
//     What excess remains between dense samples is removed by slowing the motion uniformly,
//     q(t) -> q(t / lambda) with lambda >= 1 (velocities / lambda, accelerations / lambda^2).
//     lambda is computed from the rows themselves (largest ratio to the limits, times
//     1 + safety_margin), and rounded up so that the duration is a whole number of row periods:
//     the last row is the end of the path. Changing lambda moves the rows along the path, so this
//     repeats until every row is within every limit (lambda only grows).
//     With `enforce_torque_limits: true` lambda then keeps growing until every row's torque (RNEA
//     with the tool's payload) is within its limit (torque_time_scale.hpp): gravity does not
//     scale, so rows where it alone exceeds a limit stay as they are and the verdict says so.
//  6. Each row's tool pose (the TCP's, with a tool) is the forward kinematics of that row's joints.
//  7. The verdict (check_trajectory) and the warnings (kinematic time scale above
//     kTimeScaleWarning, dense time above kTimeRatioWarning times the cost's, torque slowing
//     capped).
#include <array>
#include <cstddef>
#include <limits>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "trajswarm/path/nurbs.hpp"
#include "trajswarm/problem/trajectory_check.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm {

// Above these the export warns: the rows had to be slowed this much to respect the limits between
// dense samples, or the dense path takes this much longer than the cost's timing said.
constexpr double kTimeScaleWarning = 1.1;
constexpr double kTimeRatioWarning = 1.1;

struct ExportOptions {
    int density_factor = 10;      // certificate samples per optimisation sample interval
    int timing_refinement = 8;    // dense path samples per certificate sample interval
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

    NurbsCurve curve;    // the path of the exported decision vector
    CostBreakdown cost;  // the cost of x, whose execution time is the time law of the rows
    DenseCheck dense;
    Eigen::MatrixXd dense_joints;   // 6 x dense.samples, the certificate samples
    int timing_samples = 0;         // dense path samples: (dense.samples - 1) * refinement + 1
    int timing_failed_samples = 0;  // unreachable or out-of-limits dense path samples
    double dense_duration = 0.0;    // minimum time of the dense path samples (s)
    double time_scale = 1.0;        // lambda >= 1
    // lambda for the velocity and acceleration limits alone; time_scale / kinematic_time_scale is
    // the further slowing for the torque limits (1 unless the scenario enforces them).
    double kinematic_time_scale = 1.0;
    double duration = 0.0;  // of the rows: lambda * dense_duration (s)
    double rate_hz = 0.0;
    int scaling_rounds = 0;  // row samplings until every row was within the limits
    std::vector<TrajectoryRow> rows;
    // Largest |qd_j| / vmax_j and |qdd_j| / amax_j over rows and joints (<= 1).
    double max_velocity_ratio = 0.0;
    double max_acceleration_ratio = 0.0;
    bool rows_within_joint_limits = false;  // every row's q within the position limits
    TrajectoryVerdict verdict;              // check_trajectory on the rows
    std::vector<std::string> warnings;      // e.g. a time scale above kTimeScaleWarning
    // duration / cost.execution_time (1 when the cost's time is exactly the exported one).
    double time_ratio() const {
        return cost.execution_time > 0 ? duration / cost.execution_time : 1.0;
    }
};

// Runs steps 1-7 for decision vector x (checked: Error on a wrong length, non-finite or
// out-of-bounds value, or bad options).
ExportedTrajectory export_trajectory(const CostModel& model, const std::vector<double>& x,
                                     const ExportOptions& options = {});

// "t", "q1".."q6", "qd1".."qd6", "qdd1".."qdd6", "x", "y", "z", "qw", "qx", "qy", "qz".
std::vector<std::string> trajectory_csv_columns();

// Header line, then one line per row; every number with 17 significant digits (round-trips).
void write_trajectory_csv(std::ostream& out, const ExportedTrajectory& trajectory);

}  // namespace trajswarm
