// Computed-torque tracking and trajectory torques on a smooth synthetic trajectory of the KR15:
// a perfect model without noise tracks to 1e-6 rad; mismatch and noise make errors the GA reduces;
// the torque peaks and ratios; the held-loop stability measure; bad input refused.
#include <gtest/gtest.h>

#include <sstream>

#include <Eigen/Eigenvalues>

#include "test_support.hpp"
#include "trajswarm/control/computed_torque.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/trajectory_torques.hpp"

using namespace trajswarm;
using trajswarm::test::load_kr15;

namespace {

// q_j(t) = c_j + a_j (s - sin(2 pi s) / (2 pi)), s = t / T, at 250 Hz: starts and ends at rest
// with zero acceleration.
std::vector<TrajectoryRow> smooth_rows(double duration = 1.2) {
    const double c[6] = {0.1, -1.2, 0.5, 0.2, 0.9, -0.3};
    const double a[6] = {1.0, 0.6, -0.8, 1.5, -0.7, 2.0};
    const int count = static_cast<int>(std::round(duration * 250)) + 1;
    std::vector<TrajectoryRow> rows(count);
    for (int k = 0; k < count; ++k) {
        TrajectoryRow& r = rows[k];
        r.t = k / 250.0;
        const double s = r.t / duration, w = 2 * M_PI;
        for (int j = 0; j < 6; ++j) {
            r.q[j] = c[j] + a[j] * (s - std::sin(w * s) / w);
            r.qd[j] = a[j] * (1 - std::cos(w * s)) / duration;
            r.qdd[j] = a[j] * w * std::sin(w * s) / (duration * duration);
        }
    }
    return rows;
}

Payload rated_payload() {
    Payload p;
    p.mass = 15;
    p.centre_of_mass = Eigen::Vector3d(0, 0, 0.1);
    p.inertia = Eigen::Vector3d(0.06, 0.06, 0.06).asDiagonal();
    return p;
}

}  // namespace

TEST(ComputedTorque, PerfectModelWithoutNoiseTracksTo1e6) {
    const RobotModel robot = load_kr15();
    TrackingOptions o;
    o.payload_error_percent = 0;
    o.inertia_error_percent = 0;
    o.noise_q_rad = 0;
    o.noise_qd_rad_s = 0;
    const TrackingSimulation sim(robot, rated_payload(), DesiredTrajectory(smooth_rows()), o);
    const TrackingRun run = sim.run(critically_damped_gains(6, 10.0), true);
    EXPECT_LT(run.metrics.max_error_rad, 1e-6);
    EXPECT_GT(run.metrics.max_torque_ratio, 0.05);  // the arm really works
    EXPECT_LT(run.metrics.max_torque_ratio, 1.0);
    EXPECT_EQ(run.metrics.saturated_fraction, 0.0);
    ASSERT_EQ(static_cast<int>(run.samples.size()), run.metrics.steps);
    EXPECT_EQ(run.metrics.steps, 1400);  // (1.2 + 0.2) s at 1 kHz
}

TEST(ComputedTorque, MismatchAndNoiseCauseErrorsThatGrowWithTheMismatch) {
    const RobotModel robot = load_kr15();
    TrackingOptions small, large;
    small.payload_error_percent = 5;
    small.inertia_error_percent = 2;
    large.payload_error_percent = 40;
    large.inertia_error_percent = 20;
    const Gains gains = critically_damped_gains(6, 10.0);
    const auto a =
        TrackingSimulation(robot, rated_payload(), DesiredTrajectory(smooth_rows()), small)
            .run(gains, false);
    const auto b =
        TrackingSimulation(robot, rated_payload(), DesiredTrajectory(smooth_rows()), large)
            .run(gains, false);
    EXPECT_GT(a.metrics.max_error_rad, 1e-5);
    EXPECT_GT(b.metrics.max_error_rad, a.metrics.max_error_rad);
    // Same seed, same result.
    const auto again =
        TrackingSimulation(robot, rated_payload(), DesiredTrajectory(smooth_rows()), small)
            .run(gains, false);
    EXPECT_EQ(again.metrics.itae, a.metrics.itae);
}

TEST(ComputedTorque, TunedGainsBeatTheBaseline) {
    const RobotModel robot = load_kr15();
    const TrackingSimulation sim(robot, rated_payload(), DesiredTrajectory(smooth_rows(0.8)), {});
    const Gains baseline = critically_damped_gains(6, 10.0);
    TuningOptions t;
    t.population = 10;
    t.generations = 4;
    t.threads = 2;
    const TuningResult tuned = tune_gains_ga(sim, baseline, t);
    EXPECT_LT(tuned.cost, 0.9 * tuned.baseline_cost);
    const TrackingMetrics m = sim.run(tuned.gains, false).metrics;
    EXPECT_DOUBLE_EQ(tuning_cost(m, tuned.gains, 1e-3, t), tuned.cost);
    // Reproducible from the seed.
    EXPECT_EQ(tune_gains_ga(sim, baseline, t).gains.kp, tuned.gains.kp);
}

TEST(ComputedTorque, SaturationCapsTheAppliedTorque) {
    RobotModel robot = load_kr15();
    robot.set_torque_limits({50, 50, 50, 10, 10, 5});
    const TrackingSimulation sim(robot, rated_payload(), DesiredTrajectory(smooth_rows()), {});
    const TrackingRun run = sim.run(critically_damped_gains(6, 10.0), true);
    EXPECT_GT(run.metrics.max_torque_ratio, 1.0);
    EXPECT_GT(run.metrics.saturated_fraction, 0.0);
    const double limits[6] = {50, 50, 50, 10, 10, 5};
    for (const auto& s : run.samples)
        for (int j = 0; j < 6; ++j)
            EXPECT_LE(std::abs(s[1 + 18 + j]), limits[j]);
}

TEST(ComputedTorque, HeldLoopSpectralRadiusMatchesEigenvalues) {
    for (double kp : {1.0, 100.0, 3600.0, 4e6})
        for (double kv : {0.5, 20.0, 120.0, 3000.0}) {
            const double dt = 1e-3;
            Eigen::Matrix2d a;
            a << 1 - kp * dt * dt / 2, dt - kv * dt * dt / 2, -kp * dt, 1 - kv * dt;
            const double expected = a.eigenvalues().cwiseAbs().maxCoeff();
            EXPECT_NEAR(held_loop_spectral_radius(kp, kv, dt), expected, 1e-12);
        }
    EXPECT_LT(held_loop_spectral_radius(100, 20, 1e-3), 1.0);
    EXPECT_GT(held_loop_spectral_radius(4e6, 3000, 1e-3), 1.0);  // too stiff for 1 kHz
    TuningOptions t;
    TrackingMetrics m;
    m.criterion = 1.0;
    EXPECT_TRUE(std::isinf(tuning_cost(m, Gains{{4e6}, {3000}}, 1e-3, t)));
    EXPECT_DOUBLE_EQ(tuning_cost(m, Gains{{100}, {20}}, 1e-3, t), 1.0);
}

TEST(ComputedTorque, BadInputRefused) {
    const RobotModel robot = load_kr15();
    EXPECT_THROW(validate_gains(Gains{{1, 2}, {1, 2}}, 6), Error);
    Gains g = critically_damped_gains(6, 10);
    g.kp[2] = std::nan("");
    EXPECT_THROW(validate_gains(g, 6), Error);
    g = critically_damped_gains(6, 10);
    g.kv[4] = -1;
    EXPECT_THROW(validate_gains(g, 6), Error);
    TrackingOptions o;
    o.rate_hz = 500;
    EXPECT_THROW(validate_tracking_options(o), Error);
    o = {};
    o.noise_q_rad = std::nan("");
    EXPECT_THROW(validate_tracking_options(o), Error);
    o = {};
    o.payload_error_percent = -100;
    EXPECT_THROW(validate_tracking_options(o), Error);
    EXPECT_THROW(parse_tracking_criterion("iae"), Error);
    auto rows = smooth_rows();
    rows[3].t = rows[2].t;
    EXPECT_THROW(DesiredTrajectory{rows}, Error);
    rows = smooth_rows();
    rows[5].qd[1] = std::nan("");
    EXPECT_THROW(DesiredTrajectory{rows}, Error);
    TuningOptions t;
    t.wn_min = std::nan("");
    EXPECT_THROW(validate_tuning_options(t), Error);
    // No torque limits: tracking refuses.
    RobotModel bare = RobotModel::from_urdf_file(test::deploy_path("robots/kr15/kr15.urdf"));
    EXPECT_THROW(TrackingSimulation(bare, rated_payload(), DesiredTrajectory(smooth_rows()), {}),
                 Error);
}

TEST(ComputedTorque, DesiredTrajectoryInterpolatesRowsAndHoldsTheEnd) {
    const auto rows = smooth_rows();
    const DesiredTrajectory d(rows);
    double q[6], qd[6], qdd[6];
    d.sample(rows[10].t, q, qd, qdd);
    for (int j = 0; j < 6; ++j) {
        EXPECT_NEAR(q[j], rows[10].q[j], 1e-14);
        EXPECT_NEAR(qdd[j], rows[10].qdd[j], 1e-9);
    }
    // Between rows the quintic matches the analytic motion closely.
    const double t = 0.5 * (rows[100].t + rows[101].t), s = t / 1.2, w = 2 * M_PI;
    d.sample(t, q, qd, qdd);
    EXPECT_NEAR(q[0], 0.1 + (s - std::sin(w * s) / w), 1e-10);
    EXPECT_NEAR(qd[0], (1 - std::cos(w * s)) / 1.2, 1e-7);
    d.sample(5.0, q, qd, qdd);
    EXPECT_DOUBLE_EQ(q[5], rows.back().q[5]);
    EXPECT_EQ(qd[5], 0.0);
}

TEST(TrajectoryTorques, PeaksAndRatiosOfTheRows) {
    const RobotModel robot = load_kr15();
    const DynamicsModel model(robot, rated_payload());
    const auto rows = smooth_rows();
    const TrajectoryTorques torques = trajectory_torques(model, rows);
    ASSERT_EQ(torques.tau.size(), rows.size());
    DynamicsData data(model);
    double peak[6] = {};
    for (std::size_t r = 0; r < rows.size(); ++r) {
        inverse_dynamics(model, rows[r].q.data(), rows[r].qd.data(), rows[r].qdd.data(), data);
        for (int j = 0; j < 6; ++j) {
            EXPECT_EQ(torques.tau[r][j], data.tau(j));
            peak[j] = std::max(peak[j], std::abs(data.tau(j)));
        }
    }
    double max_ratio = 0;
    for (int j = 0; j < 6; ++j) {
        EXPECT_EQ(torques.peak_abs[j], peak[j]);
        EXPECT_DOUBLE_EQ(torques.peak_ratio[j], peak[j] / robot.limits()[j].torque);
        max_ratio = std::max(max_ratio, torques.peak_ratio[j]);
    }
    EXPECT_DOUBLE_EQ(torques.max_ratio, max_ratio);
    EXPECT_GT(torques.peak_abs[1], 100.0);  // the shoulder holds the arm up
    EXPECT_EQ(torques.within_limits, max_ratio <= 1.0);
    std::ostringstream csv;
    write_torque_csv(csv, rows, torques);
    EXPECT_EQ(csv.str().substr(0, 31), "t,tau1,tau2,tau3,tau4,tau5,tau6");

    RobotModel bare = RobotModel::from_urdf_file(test::deploy_path("robots/kr15/kr15.urdf"));
    EXPECT_THROW(trajectory_torques(DynamicsModel(bare), rows), Error);
}
