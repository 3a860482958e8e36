#include "trajswarm/path/time_parameterization.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "time_parameterization_test_support.hpp"
#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

using namespace test;

TEST(TimeParameterization, LimitsHoldAtSamplesAndMatchIndependentReference) {
    std::mt19937 rng(12345);
    TimeParameterizationWorkspace ws;
    for (AccelerationCheck check : kBothChecks) {
        for (int N : {16, 64, 128, 500}) {
            const double ds = 1.0 / (N - 1);
            for (int trial = 0; trial < 10; ++trial) {
                const SinePath path = random_path(rng, 6);
                const Limits limits = random_limits(rng, 6);
                const Eigen::MatrixXd q = path.sample(N);
                const double T = run(q, limits, ws, check);
                ASSERT_TRUE(std::isfinite(T));
                ASSERT_GT(T, 0.0);
                const auto& t = ws.times();
                const auto& x = ws.path_speed_squared();
                const auto& u = ws.path_acceleration();
                EXPECT_EQ(t[0], 0.0);
                EXPECT_EQ(x[0], 0.0);
                EXPECT_EQ(x[N - 1], 0.0);
                double segment_sum = 0.0;
                for (int k = 0; k + 1 < N; ++k) {
                    ASSERT_GT(t[k + 1], t[k]) << "N=" << N << " k=" << k;
                    segment_sum += 2 * ds / (std::sqrt(x[k]) + std::sqrt(x[k + 1]));
                    EXPECT_NEAR(x[k + 1], x[k] + 2 * ds * u[k], 1e-12 * (1 + x[k]));
                }
                EXPECT_NEAR(T, segment_sum, 1e-12 * T);
                EXPECT_EQ(T, ws.duration());
                EXPECT_EQ(T, t[N - 1]);
                for (int k = 0; k < N; ++k) {
                    EXPECT_LE(excess(ws.velocities().col(k).data(), limits.vmax), 1e-9);
                    EXPECT_LE(excess(ws.accelerations().col(k).data(), limits.amax), 1e-9);
                    // Reported values follow from x, u and the path derivatives.
                    const double sdot = std::sqrt(x[k]);
                    const double uk = u[std::min(k, N - 2)];
                    for (int j = 0; j < 6; ++j) {
                        EXPECT_DOUBLE_EQ(ws.velocities()(j, k), ws.dq_ds()(j, k) * sdot);
                        EXPECT_NEAR(ws.accelerations()(j, k),
                                    ws.dq_ds()(j, k) * uk + ws.d2q_ds2()(j, k) * x[k],
                                    1e-12 * limits.amax[j]);
                        if (check == AccelerationCheck::kAtBothSegmentEnds && k > 0) {
                            const double left =
                                ws.dq_ds()(j, k) * u[k - 1] + ws.d2q_ds2()(j, k) * x[k];
                            EXPECT_LE(std::abs(left), limits.amax[j] * (1 + 1e-9));
                        }
                    }
                }
                // Finite-difference derivatives against the analytic ones. Truncation errors:
                // q' central ds^2/6 |q'''|, one-sided ds^2/3 |q'''|; q'' central ds^2/12 |q''''|,
                // one-sided 11/12 ds^2 |q''''|; here |q'''| <= 2.6e3 and |q''''| <= 2.4e4.
                for (int k = 0; k < N; ++k) {
                    const double s = k * ds;
                    for (int j = 0; j < 6; ++j) {
                        EXPECT_NEAR(ws.dq_ds()(j, k), path.d1(j, s), 1e3 * ds * ds);
                        EXPECT_NEAR(ws.d2q_ds2()(j, k), path.d2(j, s), 2.5e4 * ds * ds);
                    }
                }
                EXPECT_NEAR(T, reference_duration(q, limits, check), 1e-9 * T) << "N=" << N;
            }
        }
    }
}

// Only the reported samples (q_k, t_k) are used: the executed motion through them is C1 with
// |qdd_j| <= A_j on [t_{k-1}, t_{k+1}], so the three-point derivative D (exact for quadratics)
// satisfies |D - qd_j(t_k)| <= A_j h1 h2 / (h1 + h2); also |slopes| <= vmax and twice the second
// divided difference (a weighted mean of qdd) lies within +-A_j.
TEST(TimeParameterization, TimedSamplesAgreeWithReportedVelocitiesAndLimits) {
    std::mt19937 rng(2024);
    TimeParameterizationWorkspace ws;
    for (AccelerationCheck check : kBothChecks) {
        for (int N : {64, 128, 500}) {
            for (int trial = 0; trial < 10; ++trial) {
                const SinePath path = random_path(rng, 6);
                const Limits limits = random_limits(rng, 6);
                const Eigen::MatrixXd q = path.sample(N);
                run(q, limits, ws, check);
                const auto& t = ws.times();
                double worst_ratio = 0.0;
                for (int k = 1; k + 1 < N; ++k) {
                    const double h1 = t[k] - t[k - 1], h2 = t[k + 1] - t[k];
                    for (int j = 0; j < 6; ++j) {
                        const double a_bound =
                            std::max(between_sample_bounds(limits, ws, j, k - 1).acceleration,
                                     between_sample_bounds(limits, ws, j, k).acceleration);
                        const double v_bound = between_sample_bounds(limits, ws, j, k).velocity;
                        const double back = (q(j, k) - q(j, k - 1)) / h1;
                        const double fwd = (q(j, k + 1) - q(j, k)) / h2;
                        const double derivative = (h1 * fwd + h2 * back) / (h1 + h2);
                        const double tolerance = a_bound * h1 * h2 / (h1 + h2);
                        const double error = std::abs(derivative - ws.velocities()(j, k));
                        EXPECT_LE(error, tolerance + 1e-12) << "N=" << N << " k=" << k;
                        worst_ratio = std::max(worst_ratio, error / tolerance);
                        EXPECT_LE(std::abs(fwd), v_bound * (1 + 1e-12));
                        EXPECT_LE(std::abs(2 * (fwd - back) / (h1 + h2)), a_bound * (1 + 1e-9));
                    }
                }
                // The bound is approached somewhere, so it is not vacuous.
                EXPECT_GT(worst_ratio, 0.1);
            }
        }
    }
}

// Single joint, q(s) = D s: minimum time D/v + v/a (trapezoid) or 2 sqrt(D/a) (triangle).
TEST(TimeParameterization, StraightLineMatchesAnalyticMinimumTime) {
    TimeParameterizationWorkspace ws;
    const int N = 2000;
    struct Case {
        double distance, vmax, amax;
    };
    int trapezoids = 0, triangles = 0;
    for (const Case& c :
         {Case{1.0, 1.0, 1.0}, Case{2.0, 1.0, 3.0}, Case{0.3, 1.0, 1.0}, Case{0.5, 2.0, 4.0},
          Case{3.0, 0.5, 0.2}, Case{-1.5, 0.8, 2.5}, Case{0.05, 3.0, 10.0}, Case{4.0, 1.5, 0.5}}) {
        Eigen::MatrixXd q(1, N);
        for (int k = 0; k < N; ++k) {
            q(0, k) = c.distance * k / (N - 1);
        }
        const double d = std::abs(c.distance);
        const bool trapezoid = d >= c.vmax * c.vmax / c.amax;
        (trapezoid ? trapezoids : triangles)++;
        const double expected =
            trapezoid ? d / c.vmax + c.vmax / c.amax : 2 * std::sqrt(d / c.amax);
        for (AccelerationCheck check : kBothChecks) {
            const double T =
                time_parameterize_checked(q, Eigen::VectorXd::Constant(1, c.vmax),
                                          Eigen::VectorXd::Constant(1, c.amax), ws, check);
            EXPECT_NEAR(T, expected, 1e-3 * expected) << "D=" << c.distance;
            // Peak speed: v for a trapezoid, sqrt(a D) for a triangle.
            const double peak = ws.velocities().cwiseAbs().maxCoeff();
            EXPECT_NEAR(peak, trapezoid ? c.vmax : std::sqrt(c.amax * d), 2e-3 * peak);
        }
    }
    EXPECT_GE(trapezoids, 3);
    EXPECT_GE(triangles, 3);
}

TEST(TimeParameterization, RaisingAnyLimitNeverIncreasesDuration) {
    std::mt19937 rng(777);
    std::uniform_int_distribution<int> joint(0, 5), sizes(0, 3);
    std::uniform_real_distribution<double> factor(1.0, 2.0);
    const int sample_counts[] = {16, 32, 64, 128};
    TimeParameterizationWorkspace ws;
    int strictly_faster = 0;
    for (AccelerationCheck check : kBothChecks) {
        for (int trial = 0; trial < 300; ++trial) {
            const int N = sample_counts[sizes(rng)];
            const Eigen::MatrixXd q = random_path(rng, 6).sample(N);
            const Limits limits = random_limits(rng, 6);
            const double T = run(q, limits, ws, check);
            Limits raised = limits;
            const int j = joint(rng);
            (trial % 2 == 0 ? raised.vmax[j] : raised.amax[j]) *= factor(rng);
            const double T_raised = run(q, raised, ws, check);
            EXPECT_LE(T_raised, T * (1 + 1e-12)) << "trial " << trial << " N=" << N;
            strictly_faster += T_raised < T * (1 - 1e-6);
        }
    }
    // Many single-limit raises change T (the others raise a limit that never binds).
    EXPECT_GT(strictly_faster, 120);
}

// The discrete optimum converges (first order in ds) to the continuous one; both checks agree.
TEST(TimeParameterization, DurationConvergesAsSamplingRefines) {
    std::mt19937 rng(99);
    TimeParameterizationWorkspace ws;
    for (int trial = 0; trial < 3; ++trial) {
        const SinePath path = random_path(rng, 6);
        const Limits limits = random_limits(rng, 6);
        const double fine = run(path.sample(4096), limits, ws);
        const double medium = run(path.sample(1024), limits, ws);
        const double fine_both =
            run(path.sample(4096), limits, ws, AccelerationCheck::kAtBothSegmentEnds);
        EXPECT_NEAR(medium, fine, 2e-3 * fine);
        EXPECT_NEAR(fine_both, fine, 2e-3 * fine);
    }
}

TEST(TimeParameterization, JointThatDoesNotMoveImposesNothing) {
    std::mt19937 rng(5);
    TimeParameterizationWorkspace ws5, ws6;
    for (int trial = 0; trial < 10; ++trial) {
        const Eigen::MatrixXd q5 = random_path(rng, 5).sample(64);
        const Limits limits5 = random_limits(rng, 5);
        Eigen::MatrixXd q6(6, 64);
        q6 << q5.topRows(2), Eigen::RowVectorXd::Constant(64, 0.7), q5.bottomRows(3);
        Limits limits6{Eigen::VectorXd(6), Eigen::VectorXd(6)};
        limits6.vmax << limits5.vmax.head(2), 1e-3, limits5.vmax.tail(3);
        limits6.amax << limits5.amax.head(2), 1e-3, limits5.amax.tail(3);
        const double T5 = run(q5, limits5, ws5);
        const double T6 = run(q6, limits6, ws6);
        EXPECT_EQ(T5, T6);
        EXPECT_EQ(ws6.velocities().row(2).cwiseAbs().maxCoeff(), 0.0);
        EXPECT_EQ(ws6.accelerations().row(2).cwiseAbs().maxCoeff(), 0.0);
    }
}

TEST(TimeParameterization, PathThatNeverMovesTakesZeroTime) {
    TimeParameterizationWorkspace ws;
    const Limits limits{Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(3)};
    for (int N : {2, 3, 50}) {
        Eigen::MatrixXd q(3, N);
        q.colwise() = Eigen::Vector3d(0.1, -0.2, 0.3);
        EXPECT_EQ(run(q, limits, ws), 0.0);
        EXPECT_EQ(ws.times().cwiseAbs().maxCoeff(), 0.0);
        EXPECT_EQ(ws.velocities().cwiseAbs().maxCoeff(), 0.0);
        EXPECT_EQ(ws.accelerations().cwiseAbs().maxCoeff(), 0.0);
        double p[3], v[3], a[3];
        ws.sample_at(0.5, p, v, a);
        EXPECT_EQ(p[1], -0.2);
        EXPECT_EQ(v[1], 0.0);
        EXPECT_EQ(a[1], 0.0);
    }
}

// A stretch where nothing moves has no speed limit: it must take (numerically) no time, without
// inf or NaN, and the rest of the path must be timed as if the stretch were not there.
TEST(TimeParameterization, StationaryStretchTakesNegligibleTime) {
    const int still = 40, moving = 200, N = still + moving;
    // Quintic smoothstep: zero velocity and acceleration at both ends, so no kink at the joint.
    auto smoothstep = [](double z) { return z * z * z * (10 - 15 * z + 6 * z * z); };
    Eigen::MatrixXd q(2, N), q_moving(2, moving);
    for (int k = 0; k < N; ++k) {
        const double z = k < still ? 0.0 : static_cast<double>(k - still) / (moving - 1);
        q(0, k) = 1.0 + 2.0 * smoothstep(z);
        q(1, k) = -0.5 * smoothstep(z);
        if (k >= still) {
            q_moving.col(k - still) = q.col(k);
        }
    }
    const Limits limits{Eigen::Vector2d(1.0, 0.4), Eigen::Vector2d(2.0, 1.0)};
    TimeParameterizationWorkspace ws, ws_moving;
    const double T = run(q, limits, ws);
    // q_moving holds the moving samples alone. T does not depend on how s is scaled, so the two
    // differ only through the finite differences at the junction.
    const double T_moving = run(q_moving, limits, ws_moving);
    ASSERT_TRUE(std::isfinite(T));
    EXPECT_NEAR(T, T_moving, 5e-3 * T_moving);
    EXPECT_LT(ws.times()[still - 1], 1e-50);
    for (int k = 0; k < N; ++k) {
        ASSERT_TRUE(std::isfinite(ws.path_speed_squared()[k]));
        EXPECT_LE(excess(ws.velocities().col(k).data(), limits.vmax), 1e-9);
        EXPECT_LE(excess(ws.accelerations().col(k).data(), limits.amax), 1e-9);
        if (k + 1 < N) {
            ASSERT_TRUE(std::isfinite(ws.path_acceleration()[k]));
            EXPECT_GE(ws.times()[k + 1], ws.times()[k]);
        }
    }
    double p[2], v[2], a[2];
    for (double t = 0; t <= T; t += T / 97) {
        ws.sample_at(t, p, v, a);
        ASSERT_TRUE(std::isfinite(p[0] + p[1] + v[0] + v[1] + a[0] + a[1])) << t;
    }
}

TEST(TimeParameterization, ThreeSamplesAreEnoughTwoMovingSamplesAreNot) {
    TimeParameterizationWorkspace ws;
    const double D = 0.8, vmax = 1.1, amax = 2.0;
    // N = 3, q = D s: q' = D, q'' = 0; x_1 <= min(v^2 / D^2, 2 ds a / D) with ds = 1/2,
    // T = 2 * (2 ds / sqrt(x_1)).
    Eigen::MatrixXd q3(1, 3);
    q3 << 0.0, D / 2, D;
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(1, vmax),
                          a = Eigen::VectorXd::Constant(1, amax);
    const double x1 = std::min(vmax * vmax / (D * D), amax / D);
    EXPECT_NEAR(time_parameterize_checked(q3, v, a, ws), 2 / std::sqrt(x1), 1e-12);
    Eigen::MatrixXd q2(1, 2);
    q2 << 0.0, D;
    EXPECT_THROW(time_parameterize_checked(q2, v, a, ws), Error);
    EXPECT_EQ(time_parameterize(q2, v.data(), a.data(), ws),
              std::numeric_limits<double>::infinity());
}

void expect_error_mentioning(const std::function<void()>& call, const std::string& word) {
    try {
        call();
        ADD_FAILURE() << "no Error thrown, expected one mentioning '" << word << "'";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
}

TEST(TimeParameterization, BadInputsThrowNamingTheProblem) {
    TimeParameterizationWorkspace ws;
    const Eigen::MatrixXd q = Eigen::MatrixXd::Random(3, 10);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(3);
    auto call = [&](const Eigen::MatrixXd& path, const Eigen::VectorXd& v,
                    const Eigen::VectorXd& a) {
        return [&ws, path, v, a] { time_parameterize_checked(path, v, a, ws); };
    };
    expect_error_mentioning(call(Eigen::MatrixXd::Zero(3, 1), ones, ones), "at least 2");
    expect_error_mentioning(call(Eigen::MatrixXd::Zero(0, 5), ones, ones), "no joints");
    expect_error_mentioning(call(q, Eigen::VectorXd::Ones(2), ones), "velocity limits");
    expect_error_mentioning(call(q, ones, Eigen::VectorXd::Ones(4)), "acceleration limits");
    Eigen::VectorXd bad = ones;
    bad[1] = 0.0;
    expect_error_mentioning(call(q, bad, ones), "velocity limit of joint 1");
    bad[1] = -2.0;
    expect_error_mentioning(call(q, ones, bad), "acceleration limit of joint 1");
    bad[1] = std::numeric_limits<double>::infinity();
    expect_error_mentioning(call(q, bad, ones), "velocity limit of joint 1");
    bad[1] = std::numeric_limits<double>::quiet_NaN();
    expect_error_mentioning(call(q, ones, bad), "acceleration limit of joint 1");
    Eigen::MatrixXd nan_path = q;
    nan_path(2, 7) = std::numeric_limits<double>::quiet_NaN();
    expect_error_mentioning(call(nan_path, ones, ones), "sample 7 of joint 2");
    expect_error_mentioning(call(q.leftCols(2), ones, ones), "at least 3 samples");
    expect_error_mentioning([] { TimeParameterizationWorkspace(0, 5); }, "joint");
    expect_error_mentioning([] { TimeParameterizationWorkspace(2, 1); }, "samples");
}

TEST(TimeParameterization, SpeedSanity) {
    std::mt19937 rng(1);
    const Eigen::MatrixXd q = random_path(rng, 6).sample(64);
    const Limits limits = random_limits(rng, 6);
    TimeParameterizationWorkspace ws(6, 64);
    for (AccelerationCheck check : kBothChecks) {
        const int calls = 2000;
        double sum = 0.0;
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < calls; ++i) {
            sum += time_parameterize(q, limits.vmax.data(), limits.amax.data(), ws, check);
        }
        const double us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
                .count() /
            calls;
        std::printf(
            "time_parameterize 6 joints x 64 samples (%s): %.2f us per call\n",
            check == AccelerationCheck::kAtSegmentStart ? "kAtSegmentStart" : "kAtBothSegmentEnds",
            us);
        EXPECT_GT(sum, 0.0);
    }
}

}  // namespace
}  // namespace trajswarm
