#include "trajswarm/problem/trajectory_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "trajswarm/collision/fcl_distance.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/path/time_parameterization.hpp"
#include "trajswarm/problem/torque_time_scale.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm {
namespace {

constexpr int kMaxScalingRounds = 100;
// The dense path is sampled again with twice the samples while the rows had to be slowed by more
// than this, up to 2^kMaxRefinementDoublings times the configured refinement.
constexpr double kRefineAboveTimeScale = 1.02;
constexpr int kMaxRefinementDoublings = 4;
// With torque limits enforced, the rows are slowed for the torques up to this time scale in all.
constexpr double kMaxTorqueTimeScale = 20.0;

void validate_options(const ExportOptions& o) {
    if (o.density_factor < 1) {
        throw Error("export: density_factor must be at least 1, got " +
                    std::to_string(o.density_factor));
    }
    if (o.timing_refinement < 1) {
        throw Error("export: timing_refinement must be at least 1, got " +
                    std::to_string(o.timing_refinement));
    }
    if (!(std::isfinite(o.rate_hz) && o.rate_hz > 0)) {
        throw Error("export: rate_hz must be finite and positive");
    }
    if (!(std::isfinite(o.safety_margin) && o.safety_margin >= 0 && o.safety_margin < 0.1)) {
        throw Error("export: safety_margin must be in [0, 0.1)");
    }
}

enum class SampleStatus : unsigned char { ok, unreachable, joint_limit };

// Step 2: IK along the curve at `samples` parameters uniform in [0, 1], on the start branch,
// continuing the previous sample (a failed sample holds the previous configuration).
Eigen::MatrixXd sample_joints(const CostModel& model, const NurbsCurve& curve, int samples,
                              std::vector<SampleStatus>& status) {
    const Scenario& scenario = model.scenario();
    Eigen::MatrixXd joints(6, samples);
    status.assign(static_cast<std::size_t>(samples), SampleStatus::ok);
    std::copy(scenario.start_joints.begin(), scenario.start_joints.end(), joints.col(0).data());
    for (int k = 1; k < samples; ++k) {
        const double u = static_cast<double>(k) / (samples - 1);
        Transform target;
        target.rotation = model.path().orientation_at(u).toRotationMatrix();
        target.translation = curve.point(u);
        Joints previous;
        std::copy(joints.col(k - 1).data(), joints.col(k - 1).data() + kArmJoints,
                  previous.begin());
        const IkContinuation ik = model.ik().solve_continuous(target, previous, scenario.branch);
        // Off the branch or out of range: hold the previous configuration, as the cost does.
        const Joints& q = ik.status == IkStatus::kOk ? ik.joints : previous;
        std::copy(q.begin(), q.end(), joints.col(k).data());
        if (ik.status != IkStatus::kOk) {
            status[static_cast<std::size_t>(k)] = ik.status == IkStatus::kOutsideLimits
                                                      ? SampleStatus::joint_limit
                                                      : SampleStatus::unreachable;
        }
    }
    return joints;
}

// Step 2: the FCL certificate and the manipulability at every certificate sample.
void certify(const CostModel& model, ExportedTrajectory& out) {
    const Scenario& scenario = model.scenario();
    const RobotModel& robot = model.robot();
    KinematicsData kinematics(robot);
    DenseCheck& check = out.dense;
    std::vector<WorldSphere> spheres(robot.collision_spheres().size());
    for (int k = 0; k < check.samples; ++k) {
        const double* q = out.dense_joints.col(k).data();
        forward_kinematics(robot, q, kinematics);
        compute_jacobian(robot, kinematics);
        check.min_manipulability = std::min(check.min_manipulability, manipulability(kinematics));
        if (scenario.obstacles.empty()) {
            continue;
        }
        for (std::size_t s = 0; s < spheres.size(); ++s) {
            spheres[s] = {collision_sphere_centre(robot, kinematics, static_cast<int>(s)),
                          robot.collision_spheres()[s].radius};
        }
        const FclClearance c =
            fcl_min_clearance(spheres, scenario.obstacles, &model.active_pairs());
        if (c.sphere_index != FclClearance::kNone && c.clearance < check.certified_min_clearance) {
            check.certified_min_clearance = c.clearance;
            check.clearance_sample = k;
            check.clearance_link = robot.collision_spheres()[c.sphere_index].link_name;
            check.clearance_obstacle = scenario.obstacles[c.obstacle_index].name;
        }
    }
}

// Rows of the timed path slowed by lambda, every 1 / rate seconds, n_intervals + 1 of them.
void sample_rows(const RobotModel& robot, const TimeParameterizationWorkspace& timing,
                 double lambda, int n_intervals, double rate, KinematicsData& kinematics,
                 std::vector<TrajectoryRow>& rows) {
    rows.resize(static_cast<std::size_t>(n_intervals) + 1);
    const double inv_lambda = 1.0 / lambda;
    for (int i = 0; i <= n_intervals; ++i) {
        TrajectoryRow& row = rows[static_cast<std::size_t>(i)];
        row.t = i / rate;
        // The last row is the end of the path exactly, whatever the rounding of i / rate.
        const double tau =
            i == n_intervals ? timing.duration() : std::min(row.t * inv_lambda, timing.duration());
        timing.sample_at(tau, row.q.data(), row.qd.data(), row.qdd.data());
        for (int j = 0; j < 6; ++j) {
            row.qd[j] *= inv_lambda;
            row.qdd[j] *= inv_lambda * inv_lambda;
        }
        forward_kinematics(robot, row.q.data(), kinematics);
        const Pose pose = Pose::from_transform(kinematics.flange);
        row.position = pose.position;
        row.orientation = pose.orientation;
        // q and -q are the same rotation: keep the sign continuous along the trajectory so that
        // plotted components do not jump (the first row keeps w >= 0).
        if (i > 0 && row.orientation.coeffs().dot(rows[i - 1].orientation.coeffs()) < 0) {
            row.orientation.coeffs() *= -1.0;
        }
    }
}

}  // namespace

ExportedTrajectory export_trajectory(const CostModel& model, const std::vector<double>& x,
                                     const ExportOptions& options) {
    validate_options(options);
    // Step 1: the cost (validates x).
    CostWorkspace cost_workspace(model);
    const CostBreakdown cost = evaluate_checked(model, x, cost_workspace);
    NurbsCurve curve = model.path().make_curve();
    model.path().build(x.data(), curve);
    ExportedTrajectory out(std::move(curve));
    out.cost = cost;

    // Steps 2-5, repeated with twice the dense samples while the rows had to be slowed by more
    // than kRefineAboveTimeScale (a sharp feature of the joint path between dense samples: the
    // interpolant's excess shrinks with the spacing), at most kMaxRefinementDoublings times.
    const RobotModel& robot = model.robot();
    Eigen::VectorXd vmax(6), amax(6);
    for (int j = 0; j < 6; ++j) {
        vmax[j] = robot.limits()[j].velocity;
        amax[j] = robot.limits()[j].acceleration;
    }
    out.rate_hz = options.rate_hz;
    KinematicsData kinematics(robot);
    TimeParameterizationWorkspace timing;
    double base_duration = 0.0;
    // Rows of the timed path slowed by at least lambda_min (a whole number of row periods), with
    // their largest ratios to the velocity and acceleration limits.
    auto sample_scaled_rows = [&](double lambda_min, int round) {
        const double periods = lambda_min * base_duration * options.rate_hz;
        const int n_intervals = static_cast<int>(std::ceil(periods));
        const double lambda =
            n_intervals > 0 ? n_intervals / (base_duration * options.rate_hz) : 1.0;
        sample_rows(robot, timing, lambda, n_intervals, options.rate_hz, kinematics, out.rows);
        double velocity_ratio = 0.0, acceleration_ratio = 0.0;
        for (const TrajectoryRow& row : out.rows) {
            for (int j = 0; j < 6; ++j) {
                velocity_ratio = std::max(velocity_ratio, std::abs(row.qd[j]) / vmax[j]);
                acceleration_ratio = std::max(acceleration_ratio, std::abs(row.qdd[j]) / amax[j]);
            }
        }
        out.time_scale = lambda;
        out.duration = n_intervals / options.rate_hz;
        out.max_velocity_ratio = velocity_ratio;
        out.max_acceleration_ratio = acceleration_ratio;
        out.scaling_rounds = round;
    };
    // The growth of lambda that the velocity and acceleration ratios ask for (1: within).
    auto kinematic_growth = [&]() {
        return std::max(1.0,
                        std::max(out.max_velocity_ratio, std::sqrt(out.max_acceleration_ratio)));
    };
    for (int doubling = 0;; ++doubling) {
        const int refinement = options.timing_refinement << doubling;
        // Steps 2-3: the certificate samples are every refinement-th dense sample.
        const int certificate_samples = options.density_factor * (model.samples() - 1) + 1;
        const int timing_samples = refinement * (certificate_samples - 1) + 1;
        out.dense = DenseCheck{};
        out.timing_failed_samples = 0;
        out.warnings.clear();
        std::vector<SampleStatus> status;
        const Eigen::MatrixXd timing_joints =
            sample_joints(model, out.curve, timing_samples, status);
        out.timing_samples = timing_samples;
        out.dense.samples = certificate_samples;
        out.dense_joints.resize(6, certificate_samples);
        for (int k = 0; k < timing_samples; ++k) {
            const SampleStatus st = status[static_cast<std::size_t>(k)];
            const bool certificate = k % refinement == 0;
            if (certificate) {
                out.dense_joints.col(k / refinement) = timing_joints.col(k);
                out.dense.unreachable_samples += st == SampleStatus::unreachable;
                out.dense.joint_limit_samples += st == SampleStatus::joint_limit;
            }
            out.timing_failed_samples += st != SampleStatus::ok;
        }
        out.dense.all_reachable = out.timing_failed_samples == 0;
        certify(model, out);

        // Step 4.
        out.dense_duration = time_parameterize_checked(timing_joints, vmax, amax, timing,
                                                       AccelerationCheck::kAtBothSegmentEnds);
        if (!std::isfinite(out.dense_duration)) {
            throw Error("export: the dense path cannot be timed (infinite duration)");
        }

        // Step 5: grow lambda until every row is within the limits.
        base_duration = out.dense_duration;
        // The cost's time includes its torque time scale (1 unless torque limits are enforced).
        const double cost_time = cost.execution_time / cost.torque_time_scale;
        if (base_duration > 0.0 && cost_time > 0.0 &&
            base_duration / cost_time > kTimeRatioWarning) {
            char buffer[200];
            std::snprintf(
                buffer, sizeof buffer,
                "the dense path's minimum time %.3f s is %.2f x the cost's %.3f s: the path "
                "has features between the cost's samples (more path.samples helps)",
                base_duration, base_duration / cost_time, cost_time);
            out.warnings.push_back(buffer);
        }
        double lambda_min = 1.0;
        for (int round = 1;; ++round) {
            sample_scaled_rows(lambda_min, round);
            const double growth = kinematic_growth();
            if (out.max_velocity_ratio <= 1.0 && out.max_acceleration_ratio <= 1.0) {
                break;
            }
            if (round == kMaxScalingRounds) {
                throw Error("export: rows still exceed the limits after " +
                            std::to_string(kMaxScalingRounds) + " rescalings");
            }
            lambda_min = out.time_scale * growth * (1.0 + options.safety_margin);
        }
        if (out.time_scale <= kRefineAboveTimeScale || doubling == kMaxRefinementDoublings)
            break;
    }
    out.kinematic_time_scale = out.time_scale;

    // Step 5b, with `enforce_torque_limits`: keep slowing until every row's torque is within its
    // limit (torque_time_scale.hpp). Rows where gravity alone exceeds a limit cannot be helped and
    // are left to the verdict; so is a slowing beyond kMaxTorqueTimeScale.
    if (const DynamicsModel* dynamics = model.torque_dynamics()) {
        DynamicsData data(*dynamics);
        for (int round = 1;; ++round) {
            double scale_squared = 1.0;
            for (const TrajectoryRow& row : out.rows) {
                scale_squared =
                    std::max(scale_squared, torque_scale_demand(*dynamics, row.q.data(),
                                                                row.qd.data(), row.qdd.data(), data)
                                                .time_scale_squared);
            }
            const double growth = std::max(kinematic_growth(), std::sqrt(scale_squared));
            if (growth <= 1.0)
                break;
            const double lambda_min = out.time_scale * growth * (1.0 + options.safety_margin);
            if (round == kMaxScalingRounds || lambda_min > kMaxTorqueTimeScale) {
                char buffer[200];
                std::snprintf(buffer, sizeof buffer,
                              "the torque limits would need the rows slowed beyond %.3f x; left "
                              "at %.3f x",
                              round == kMaxScalingRounds ? lambda_min : kMaxTorqueTimeScale,
                              out.time_scale);
                out.warnings.push_back(buffer);
                break;
            }
            sample_scaled_rows(lambda_min, out.scaling_rounds + 1);
        }
    }
    out.rows_within_joint_limits = true;
    for (const TrajectoryRow& row : out.rows) {
        out.rows_within_joint_limits &= robot.within_limits(row.q.data());
    }

    // Step 7.
    out.verdict = check_trajectory(model, out.rows, options.rate_hz, out.dense.all_reachable);
    if (out.kinematic_time_scale > kTimeScaleWarning) {
        char buffer[200];
        std::snprintf(buffer, sizeof buffer,
                      "time scale %.3f: the rows had to be slowed by %.0f%% to respect the "
                      "limits between the dense samples (the path has sharp features; more "
                      "path.samples or a smoother path helps)",
                      out.kinematic_time_scale, 100.0 * (out.kinematic_time_scale - 1.0));
        out.warnings.push_back(buffer);
    }
    return out;
}

std::vector<std::string> trajectory_csv_columns() {
    std::vector<std::string> columns{"t"};
    for (const char* prefix : {"q", "qd", "qdd"}) {
        for (int j = 1; j <= 6; ++j) {
            columns.push_back(prefix + std::to_string(j));
        }
    }
    for (const char* name : {"x", "y", "z", "qw", "qx", "qy", "qz"}) {
        columns.push_back(name);
    }
    return columns;
}

void write_trajectory_csv(std::ostream& out, const ExportedTrajectory& trajectory) {
    const std::vector<std::string> columns = trajectory_csv_columns();
    for (std::size_t i = 0; i < columns.size(); ++i) {
        out << (i ? "," : "") << columns[i];
    }
    out << '\n';
    char buffer[32];
    auto put = [&](double v, bool first = false) {
        std::snprintf(buffer, sizeof buffer, "%.17g", v);
        if (!first) {
            out << ',';
        }
        out << buffer;
    };
    for (const TrajectoryRow& row : trajectory.rows) {
        put(row.t, true);
        for (const auto* values : {&row.q, &row.qd, &row.qdd}) {
            for (double v : *values) {
                put(v);
            }
        }
        for (int i = 0; i < 3; ++i) {
            put(row.position[i]);
        }
        put(row.orientation.w());
        put(row.orientation.x());
        put(row.orientation.y());
        put(row.orientation.z());
        out << '\n';
    }
}

}  // namespace trajswarm
