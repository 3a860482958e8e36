// The exported trajectory: every CSV row within the joint limits, columns and 250 Hz spacing,
// rows consistent with an independent (DH) forward kinematics, start and goal rows, velocities
// consistent with the positions, and the dense FCL re-check against an independent computation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

using namespace trajswarm;

namespace {

constexpr double kRate = 250.0;

// A short seeded plan on the shipped one-obstacle scenario: a realistic, feasible best path.
struct PlannedCase {
    Scenario scenario;
    std::unique_ptr<CostModel> model;
    PlanResult result;
    ExportedTrajectory trajectory;
};

const PlannedCase& planned_case() {
    static const PlannedCase* instance = [] {
        Scenario sc = load_scenario(test::deploy_path("scenarios/one_obstacle.yaml"));
        auto model = std::make_unique<CostModel>(sc);
        PlanOptions options;
        options.algorithm = "pso";
        options.seed = 7;
        options.threads = 1;
        options.budget.max_evaluations = 3000;
        PlanResult result = plan(*model, options);
        ExportedTrajectory trajectory = export_trajectory(*model, result.x);
        return new PlannedCase{std::move(sc), std::move(model), std::move(result),
                               std::move(trajectory)};
    }();
    return *instance;
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream in(line);
    std::string field;
    while (std::getline(in, field, ',')) {
        fields.push_back(field);
    }
    return fields;
}

// The CSV parsed back: header and rows of numbers.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<double>> rows;
};

Csv parse_csv(const std::string& text) {
    Csv csv;
    std::stringstream in(text);
    std::string line;
    std::getline(in, line);
    csv.header = split(line);
    while (std::getline(in, line)) {
        std::vector<double> values;
        for (const std::string& field : split(line)) {
            char* end = nullptr;
            values.push_back(std::strtod(field.c_str(), &end));
            EXPECT_EQ(*end, '\0') << "not a number: " << field;
        }
        csv.rows.push_back(values);
    }
    return csv;
}

double median(std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
}

Csv exported_csv(const ExportedTrajectory& trajectory) {
    std::ostringstream out;
    write_trajectory_csv(out, trajectory);
    return parse_csv(out.str());
}

}  // namespace

TEST(TrajectoryExport, CsvHasTheDocumentedColumnsAndFixedRowSpacing) {
    const PlannedCase& c = planned_case();
    ASSERT_TRUE(c.result.cost.feasible);
    const Csv csv = exported_csv(c.trajectory);
    const std::vector<std::string> expected = {
        "t",    "q1",  "q2",  "q3",  "q4",   "q5",   "q6",   "qd1",  "qd2",
        "qd3",  "qd4", "qd5", "qd6", "qdd1", "qdd2", "qdd3", "qdd4", "qdd5",
        "qdd6", "x",   "y",   "z",   "qw",   "qx",   "qy",   "qz"};
    EXPECT_EQ(csv.header, expected);
    ASSERT_GT(csv.rows.size(), 100u);
    EXPECT_EQ(csv.rows.size(), c.trajectory.rows.size());
    for (std::size_t i = 0; i < csv.rows.size(); ++i) {
        ASSERT_EQ(csv.rows[i].size(), 26u) << "row " << i;
        EXPECT_NEAR(csv.rows[i][0], i / kRate, 1e-12) << "row " << i;
        if (i > 0) {
            EXPECT_NEAR(csv.rows[i][0] - csv.rows[i - 1][0], 1.0 / kRate, 1e-12);
        }
    }
    // The last row is the end of the motion: duration = (rows - 1) / rate = lambda * T_dense.
    EXPECT_NEAR(csv.rows.back()[0], c.trajectory.duration, 1e-12);
    EXPECT_NEAR(c.trajectory.duration, c.trajectory.time_scale * c.trajectory.dense_duration, 1e-9);
    EXPECT_GE(c.trajectory.time_scale, 1.0);
    // Rounding to whole periods plus the safety margin keep lambda close to what is needed.
    EXPECT_LT(c.trajectory.time_scale, 1.2);
}

TEST(TrajectoryExport, EveryCsvRowRespectsEveryVelocityAndAccelerationLimit) {
    const PlannedCase& c = planned_case();
    const Csv csv = exported_csv(c.trajectory);
    const auto& limits = c.scenario.robot.limits();
    double worst_velocity = 0, worst_acceleration = 0;
    for (const auto& row : csv.rows) {
        for (int j = 0; j < 6; ++j) {
            EXPECT_LE(std::abs(row[7 + j]), limits[j].velocity * (1 + 1e-9));
            EXPECT_LE(std::abs(row[13 + j]), limits[j].acceleration * (1 + 1e-9));
            worst_velocity = std::max(worst_velocity, std::abs(row[7 + j]) / limits[j].velocity);
            worst_acceleration =
                std::max(worst_acceleration, std::abs(row[13 + j]) / limits[j].acceleration);
        }
    }
    // A minimum-time motion: some limit is (nearly) active.
    EXPECT_GT(std::max(worst_velocity, worst_acceleration), 0.95);
    EXPECT_DOUBLE_EQ(worst_velocity, c.trajectory.max_velocity_ratio);
    EXPECT_DOUBLE_EQ(worst_acceleration, c.trajectory.max_acceleration_ratio);
}

TEST(TrajectoryExport, ScalingHoldsWhenTheTimingIsCoarse) {
    // Timing on the certificate samples only: the rows exceed the limits before scaling, so lambda
    // has to be found by the loop; every row must still be within the limits.
    const PlannedCase& c = planned_case();
    ExportOptions coarse;
    coarse.timing_refinement = 1;
    const ExportedTrajectory t = export_trajectory(*c.model, c.result.x, coarse);
    EXPECT_GE(t.scaling_rounds, 2);
    const auto& limits = c.scenario.robot.limits();
    for (const TrajectoryRow& row : t.rows) {
        for (int j = 0; j < 6; ++j) {
            ASSERT_LE(std::abs(row.qd[j]), limits[j].velocity * (1 + 1e-9));
            ASSERT_LE(std::abs(row.qdd[j]), limits[j].acceleration * (1 + 1e-9));
        }
    }
    EXPECT_LE(t.max_velocity_ratio, 1.0);
    EXPECT_LE(t.max_acceleration_ratio, 1.0);
}

TEST(TrajectoryExport, PosesAreTheForwardKinematicsOfEachRow) {
    const PlannedCase& c = planned_case();
    const Csv csv = exported_csv(c.trajectory);
    Eigen::Vector4d previous = Eigen::Vector4d::Zero();
    for (const auto& row : csv.rows) {
        const Transform dh = test::kr15_dh_flange(&row[1]);
        const Eigen::Vector3d position(row[19], row[20], row[21]);
        const Eigen::Quaterniond q(row[22], row[23], row[24], row[25]);
        EXPECT_NEAR(q.norm(), 1.0, 1e-12);
        // Sign kept continuous from row to row (q and -q are the same rotation).
        const Eigen::Vector4d current(row[22], row[23], row[24], row[25]);
        if (&row == &csv.rows.front()) {
            EXPECT_GE(q.w(), 0.0);
        } else {
            EXPECT_GE(current.dot(previous), 0.0);
        }
        previous = current;
        EXPECT_LT((position - dh.translation).norm(), 1e-9);
        EXPECT_LT(rotation_angle_between(q.normalized().toRotationMatrix(), dh.rotation), 1e-9);
    }
}

TEST(TrajectoryExport, StartsAtTheStartConfigurationAndEndsAtTheGoalAtRest) {
    const PlannedCase& c = planned_case();
    const Csv csv = exported_csv(c.trajectory);
    const auto& first = csv.rows.front();
    const auto& last = csv.rows.back();
    for (int j = 0; j < 6; ++j) {
        EXPECT_NEAR(first[1 + j], c.scenario.start_joints[j], 1e-12);
        EXPECT_NEAR(first[7 + j], 0.0, 1e-12);
        EXPECT_NEAR(last[7 + j], 0.0, 1e-9);
    }
    const Pose& goal = c.scenario.imposed.back().pose;
    const Transform end = test::kr15_dh_flange(&last[1]);
    EXPECT_LT((end.translation - goal.position).norm(), 1e-6);
    EXPECT_LT(rotation_angle_between(end.rotation, goal.orientation.toRotationMatrix()), 1e-6);
    // The row's own pose columns say the same.
    EXPECT_LT((Eigen::Vector3d(last[19], last[20], last[21]) - goal.position).norm(), 1e-6);
}

TEST(TrajectoryExport, VelocitiesAreTheDerivativesOfThePositions) {
    // Central differences of q over the rows against the qd column, and of qd against qdd. qdd
    // jumps where the timing switches between limits, so those compare in the median sense. An
    // unscaled column (qd without 1 / lambda, qdd without 1 / lambda^2) would be off by about
    // lambda - 1 ~ 1e-2 of the limits almost everywhere.
    const PlannedCase& c = planned_case();
    const auto& rows = c.trajectory.rows;
    const auto& limits = c.scenario.robot.limits();
    const double dt = 1.0 / kRate;
    double worst = 0;
    std::vector<double> velocity_errors, acceleration_errors;
    for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
        for (int j = 0; j < 6; ++j) {
            const double fd = (rows[i + 1].q[j] - rows[i - 1].q[j]) / (2 * dt);
            velocity_errors.push_back(std::abs(fd - rows[i].qd[j]) / limits[j].velocity);
            worst = std::max(worst, velocity_errors.back());
            const double fd2 = (rows[i + 1].qd[j] - rows[i - 1].qd[j]) / (2 * dt);
            acceleration_errors.push_back(std::abs(fd2 - rows[i].qdd[j]) / limits[j].acceleration);
        }
    }
    ASSERT_GT(c.trajectory.time_scale, 1.0);
    EXPECT_LT(worst, 0.01);
    EXPECT_LT(median(velocity_errors), 1e-4);
    EXPECT_LT(median(acceleration_errors), 5e-3);
}

TEST(TrajectoryExport, DenseRecheckMatchesAnIndependentComputation) {
    const PlannedCase& c = planned_case();
    const CostModel& model = *c.model;
    const ExportedTrajectory& t = c.trajectory;
    const int n = model.samples();
    ASSERT_EQ(t.dense.samples, 10 * (n - 1) + 1);
    ASSERT_EQ(t.dense_joints.cols(), t.dense.samples);
    EXPECT_EQ(t.timing_samples, 8 * (t.dense.samples - 1) + 1);
    EXPECT_TRUE(t.dense.all_reachable);

    // Independently: the curve of x, IK at each dense parameter nearest the previous sample, and
    // the cost's closed-form clearance (not FCL) at each configuration.
    NurbsCurve curve = model.path().make_curve();
    model.path().build(Eigen::Map<const Eigen::VectorXd>(c.result.x.data(), c.result.x.size()),
                       curve);
    CostWorkspace ws(model);
    std::array<double, 6> previous = c.scenario.start_joints;
    double closed_form_min = std::numeric_limits<double>::infinity();
    double worst_joint_gap = 0;
    for (int k = 0; k < t.dense.samples; ++k) {
        std::array<double, 6> q = previous;
        if (k > 0) {
            const double u = static_cast<double>(k) / (t.dense.samples - 1);
            Transform target{model.path().orientation_at(u).toRotationMatrix(), curve.point(u)};
            const IkNearest nearest = model.ik().solve_nearest(target, previous, c.scenario.branch);
            ASSERT_TRUE(nearest.found);
            q = nearest.joints;
        }
        for (int j = 0; j < 6; ++j) {
            worst_joint_gap = std::max(worst_joint_gap, std::abs(q[j] - t.dense_joints(j, k)));
        }
        closed_form_min = std::min(closed_form_min, configuration_clearance(model, q.data(), ws));
        previous = q;
    }
    EXPECT_LT(worst_joint_gap, 1e-12);
    EXPECT_NEAR(t.dense.certified_min_clearance, closed_form_min, 1e-9);
    EXPECT_GT(t.dense.certified_min_clearance, 0.0);
    EXPECT_EQ(t.dense.clearance_obstacle, "pillar");

    // The optimisation's samples are among the dense ones: the certificate can only be lower.
    const CostBreakdown cost = evaluate(model, c.result.x.data(), ws);
    for (int k = 0; k < n; ++k) {
        for (int j = 0; j < 6; ++j) {
            EXPECT_NEAR(ws.joints(j, k), t.dense_joints(j, 10 * k), 1e-12);
        }
    }
    EXPECT_LE(t.dense.certified_min_clearance, cost.min_clearance + 1e-12);
    EXPECT_LE(t.dense.min_manipulability, cost.min_manipulability + 1e-12);
}

TEST(TrajectoryExport, NoObstaclesMeansInfiniteClearance) {
    Scenario sc = load_scenario(test::deploy_path("scenarios/free.yaml"));
    const CostModel model(sc);
    const Eigen::VectorXd guess = model.path().initial_guess();
    const ExportedTrajectory t =
        export_trajectory(model, std::vector<double>(guess.data(), guess.data() + guess.size()));
    EXPECT_TRUE(std::isinf(t.dense.certified_min_clearance));
    EXPECT_EQ(t.dense.clearance_sample, -1);
    EXPECT_TRUE(t.dense.all_reachable);
    EXPECT_TRUE(t.rows_within_joint_limits);
    EXPECT_GT(t.rows.size(), 2u);
}

TEST(TrajectoryExport, RejectsBadInput) {
    const PlannedCase& c = planned_case();
    std::vector<double> short_x = c.result.x;
    short_x.pop_back();
    EXPECT_THROW(export_trajectory(*c.model, short_x), Error);
    std::vector<double> nan_x = c.result.x;
    nan_x[0] = std::nan("");
    EXPECT_THROW(export_trajectory(*c.model, nan_x), Error);
    ExportOptions bad;
    bad.rate_hz = 0;
    EXPECT_THROW(export_trajectory(*c.model, c.result.x, bad), Error);
    bad = ExportOptions{};
    bad.density_factor = 0;
    EXPECT_THROW(export_trajectory(*c.model, c.result.x, bad), Error);
}
