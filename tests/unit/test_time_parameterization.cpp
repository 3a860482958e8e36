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

#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr AccelerationCheck kBothChecks[] = {AccelerationCheck::kAtSegmentStart,
                                             AccelerationCheck::kAtBothSegmentEnds};

// q_j(s) = offset_j + sum_i amp_ji sin(2 pi freq_ji s + phase_ji): smooth, analytic derivatives.
struct SinePath {
    struct Term {
        double amp, freq, phase;
    };
    std::vector<double> offsets;
    std::vector<std::vector<Term>> terms;  // per joint

    int n_joints() const { return static_cast<int>(offsets.size()); }
    double value(int j, double s) const {
        double v = offsets[j];
        for (const auto& t : terms[j]) {
            v += t.amp * std::sin(2 * kPi * t.freq * s + t.phase);
        }
        return v;
    }
    double d1(int j, double s) const {
        double v = 0;
        for (const auto& t : terms[j]) {
            v += t.amp * 2 * kPi * t.freq * std::cos(2 * kPi * t.freq * s + t.phase);
        }
        return v;
    }
    double d2(int j, double s) const {
        double v = 0;
        for (const auto& t : terms[j]) {
            const double w = 2 * kPi * t.freq;
            v -= t.amp * w * w * std::sin(w * s + t.phase);
        }
        return v;
    }
    // Upper bound of |d^m q_j / ds^m| over s.
    double derivative_bound(int j, int m) const {
        double v = 0;
        for (const auto& t : terms[j]) {
            v += t.amp * std::pow(2 * kPi * t.freq, m);
        }
        return v;
    }
    Eigen::MatrixXd sample(int n_samples) const {
        Eigen::MatrixXd q(n_joints(), n_samples);
        for (int k = 0; k < n_samples; ++k) {
            for (int j = 0; j < n_joints(); ++j) {
                q(j, k) = value(j, static_cast<double>(k) / (n_samples - 1));
            }
        }
        return q;
    }
};

SinePath random_path(std::mt19937& rng, int n_joints) {
    std::uniform_real_distribution<double> amp(0.2, 1.0), freq(0.3, 1.5), phase(0.0, 2 * kPi),
        offset(-1.0, 1.0);
    SinePath path;
    for (int j = 0; j < n_joints; ++j) {
        path.offsets.push_back(offset(rng));
        path.terms.emplace_back();
        for (int i = 0; i < 3; ++i) {
            path.terms.back().push_back({amp(rng), freq(rng), phase(rng)});
        }
    }
    return path;
}

struct Limits {
    Eigen::VectorXd vmax, amax;
};

Limits random_limits(std::mt19937& rng, int n_joints) {
    std::uniform_real_distribution<double> v(0.5, 3.0), a(1.0, 10.0);
    Limits limits{Eigen::VectorXd(n_joints), Eigen::VectorXd(n_joints)};
    for (int j = 0; j < n_joints; ++j) {
        limits.vmax[j] = v(rng);
        limits.amax[j] = a(rng);
    }
    return limits;
}

double run(const Eigen::MatrixXd& q, const Limits& limits, TimeParameterizationWorkspace& ws,
           AccelerationCheck check = AccelerationCheck::kAtSegmentStart) {
    return time_parameterize_checked(q, limits.vmax, limits.amax, ws, check);
}

// Independent reference for the same discrete model: plain finite-difference formulas, u bounds
// by division, controllable sets by bisection instead of half-line intersection.
double reference_duration(const Eigen::MatrixXd& q, const Limits& limits, AccelerationCheck check) {
    const int n = static_cast<int>(q.rows());
    const int N = static_cast<int>(q.cols());
    const double ds = 1.0 / (N - 1);
    Eigen::MatrixXd d1(n, N), d2(n, N);
    for (int j = 0; j < n; ++j) {
        for (int k = 1; k + 1 < N; ++k) {
            d1(j, k) = (q(j, k + 1) - q(j, k - 1)) / (2 * ds);
            d2(j, k) = (q(j, k + 1) - 2 * q(j, k) + q(j, k - 1)) / (ds * ds);
        }
        d1(j, 0) = (-3 * q(j, 0) + 4 * q(j, 1) - q(j, 2)) / (2 * ds);
        d1(j, N - 1) = (3 * q(j, N - 1) - 4 * q(j, N - 2) + q(j, N - 3)) / (2 * ds);
        d2(j, 0) = (2 * q(j, 0) - 5 * q(j, 1) + 4 * q(j, 2) - q(j, 3)) / (ds * ds);
        d2(j, N - 1) =
            (2 * q(j, N - 1) - 5 * q(j, N - 2) + 4 * q(j, N - 3) - q(j, N - 4)) / (ds * ds);
    }
    // |g u + h x| <= c narrows [lo, hi]; near a reversal the model uses x, x + 2 ds u <= c / h.
    auto apply = [&](double g, double h, double c, double x, double& lo, double& hi) {
        if (g == 0) {
            return std::abs(h) * x <= c;
        }
        const double u1 = (-c - h * x) / g, u2 = (c - h * x) / g;
        lo = std::max(lo, std::min(u1, u2));
        const double h_upper = g > 0 ? h : -h;
        if (2 * ds * h_upper > std::abs(g)) {
            hi = std::min(hi, (c / h_upper - x) / (2 * ds));
            return x <= c / h_upper;
        }
        hi = std::min(hi, std::max(u1, u2));
        return true;
    };
    auto u_interval = [&](int k, double x, double& lo, double& hi) {
        lo = -1e300;
        hi = 1e300;
        bool ok = true;
        for (int j = 0; j < n; ++j) {
            const double c = limits.amax[j];
            ok = ok && x * d1(j, k) * d1(j, k) <= limits.vmax[j] * limits.vmax[j];
            ok = apply(d1(j, k), d2(j, k), c, x, lo, hi) && ok;
            if (k == N - 2) {
                ok = apply(d1(j, N - 1), 0.0, c, x, lo, hi) && ok;
            } else if (check == AccelerationCheck::kAtBothSegmentEnds) {
                const double b = d2(j, k + 1);
                ok = apply(d1(j, k + 1) + 2 * ds * b, b, c, x, lo, hi) && ok;
            }
        }
        return ok;
    };
    std::vector<double> controllable(N, 0.0);
    for (int k = N - 2; k >= 0; --k) {
        auto feasible = [&](double x) {
            double lo, hi;
            if (!u_interval(k, x, lo, hi)) {
                return false;
            }
            lo = std::max(lo, -x / (2 * ds));
            hi = std::min(hi, (controllable[k + 1] - x) / (2 * ds));
            return lo <= hi;
        };
        double good = 0.0, bad = 1.0;
        while (feasible(bad)) {
            good = bad;
            bad *= 2;
        }
        for (int it = 0; it < 200 && bad - good > 1e-15 * bad; ++it) {
            const double mid = 0.5 * (good + bad);
            (feasible(mid) ? good : bad) = mid;
        }
        controllable[k] = good;
    }
    double x = 0.0, duration = 0.0;
    for (int k = 0; k + 1 < N; ++k) {
        double lo, hi;
        u_interval(k, x, lo, hi);
        const double u = std::min(hi, (controllable[k + 1] - x) / (2 * ds));
        const double x_next = k == N - 2 ? 0.0 : std::max(0.0, x + 2 * ds * u);
        duration += 2 * ds / (std::sqrt(x) + std::sqrt(x_next));
        x = x_next;
    }
    return duration;
}

// Largest relative limit excess max_j(|v_j| / limit_j - 1).
double excess(const double* values, const Eigen::VectorXd& limits) {
    double worst = -1.0;
    for (int j = 0; j < limits.size(); ++j) {
        worst = std::max(worst, std::abs(values[j]) / limits[j] - 1.0);
    }
    return worst;
}

// The interpolant sample_at documents, rebuilt here independently: on segment k, joint j, the
// quintic in sigma = (s - s_k) / ds matching value, slope and curvature at both ends, found by
// solving the 6 x 6 Hermite system.
struct SegmentQuintic {
    Eigen::Matrix<double, 6, 1> coefficients;  // of sigma^0 .. sigma^5
    double ds;
    // d^m Q / ds^m at sigma.
    double derivative(int m, double sigma) const {
        double v = 0.0;
        for (int p = m; p < 6; ++p) {
            double falling = 1.0;
            for (int i = 0; i < m; ++i) {
                falling *= p - i;
            }
            v += coefficients[p] * falling * std::pow(sigma, p - m);
        }
        return v / std::pow(ds, m);
    }
};

SegmentQuintic segment_quintic(const TimeParameterizationWorkspace& ws, int j, int k) {
    const double ds = 1.0 / (ws.n_samples() - 1);
    Eigen::Matrix<double, 6, 6> conditions = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> values;
    for (int p = 0; p < 6; ++p) {
        conditions(0, p) = p == 0;
        conditions(1, p) = p == 1;
        conditions(2, p) = p == 2 ? 2.0 : 0.0;
        conditions(3, p) = 1.0;
        conditions(4, p) = p;
        conditions(5, p) = p * (p - 1.0);
    }
    values << ws.positions()(j, k), ws.dq_ds()(j, k) * ds, ws.d2q_ds2()(j, k) * ds * ds,
        ws.positions()(j, k + 1), ws.dq_ds()(j, k + 1) * ds, ws.d2q_ds2()(j, k + 1) * ds * ds;
    return {conditions.fullPivLu().solve(values), ds};
}

// Section "Between samples" of the header: how far |qdd_j| and |qd_j| may exceed the limits on
// segment k, with M_m = max |d^m Q_j / ds^m| on the segment (dense grid, 2 % margin).
struct SegmentBounds {
    double acceleration, velocity;
};
SegmentBounds between_sample_bounds(const Limits& limits, const TimeParameterizationWorkspace& ws,
                                    int j, int k) {
    const SegmentQuintic quintic = segment_quintic(ws, j, k);
    double m[4] = {0, 0, 0, 0};
    for (int i = 0; i <= 64; ++i) {
        for (int order = 1; order <= 3; ++order) {
            m[order] = std::max(m[order], 1.02 * std::abs(quintic.derivative(order, i / 64.0)));
        }
    }
    const double ds = quintic.ds;
    const double u = std::abs(ws.path_acceleration()[k]);
    const double x = std::max(ws.path_speed_squared()[k], ws.path_speed_squared()[k + 1]);
    const double acceleration = limits.amax[j] + ds * (3 * u * m[2] + x * m[3]);
    // |d^2 (Q'^2 x) / ds^2| = |2 (Q''^2 + Q' Q''') x + 8 Q' Q'' u|.
    const double curvature = 2 * (m[2] * m[2] + m[1] * m[3]) * x + 8 * m[1] * m[2] * u;
    const double velocity = std::sqrt(limits.vmax[j] * limits.vmax[j] + ds * ds / 8 * curvature);
    return {acceleration, velocity};
}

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

TEST(TimeParameterization, SampleAtReproducesSamplesAndRespectsBetweenSampleBounds) {
    std::mt19937 rng(31);
    const SinePath path = random_path(rng, 6);
    const Limits limits = random_limits(rng, 6);
    TimeParameterizationWorkspace ws;
    for (AccelerationCheck check : kBothChecks) {
        std::printf(
            "%s: N, max relative excess between samples (acceleration, velocity)\n",
            check == AccelerationCheck::kAtSegmentStart ? "kAtSegmentStart" : "kAtBothSegmentEnds");
        SegmentBounds excess_at_64{0.0, 0.0};
        for (int N : {64, 256, 1024}) {
            const Eigen::MatrixXd q = path.sample(N);
            const double T = run(q, limits, ws, check);
            double p[6], v[6], a[6];
            for (int k = 0; k < N; ++k) {
                ws.sample_at(ws.times()[k], p, v, a);
                for (int j = 0; j < 6; ++j) {
                    EXPECT_NEAR(p[j], q(j, k), 1e-12);
                    EXPECT_NEAR(v[j], ws.velocities()(j, k), 1e-9 * limits.vmax[j]);
                    EXPECT_NEAR(a[j], ws.accelerations()(j, k), 1e-9 * limits.amax[j]);
                }
            }
            ws.sample_at(-1.0, p, v, a);
            EXPECT_EQ(p[0], q(0, 0));
            ws.sample_at(T + 1.0, p, v, a);
            EXPECT_NEAR(p[0], q(0, N - 1), 1e-12);
            EXPECT_NEAR(v[0], 0.0, 1e-12);
            // Dense sampling inside every segment: sample_at against the interpolant rebuilt
            // here with s(t) = s_k + sdot_k tau + u_k tau^2 / 2, and against the bounds.
            double acceleration_excess = 0.0, velocity_excess = 0.0;
            const double ds = 1.0 / (N - 1);
            for (int k = 0; k + 1 < N; ++k) {
                SegmentBounds bounds[6];
                SegmentQuintic quintics[6];
                for (int j = 0; j < 6; ++j) {
                    bounds[j] = between_sample_bounds(limits, ws, j, k);
                    quintics[j] = segment_quintic(ws, j, k);
                }
                const double sdot_k = std::sqrt(ws.path_speed_squared()[k]);
                const double u = ws.path_acceleration()[k];
                for (int i = 1; i < 16; ++i) {
                    const double tau = (ws.times()[k + 1] - ws.times()[k]) * i / 16;
                    ws.sample_at(ws.times()[k] + tau, p, v, a);
                    const double sigma = (sdot_k * tau + 0.5 * u * tau * tau) / ds;
                    const double sdot = sdot_k + u * tau;
                    for (int j = 0; j < 6; ++j) {
                        const double q1 = quintics[j].derivative(1, sigma);
                        const double q2 = quintics[j].derivative(2, sigma);
                        EXPECT_NEAR(p[j], quintics[j].derivative(0, sigma), 1e-9);
                        EXPECT_NEAR(v[j], q1 * sdot, 1e-8 * limits.vmax[j]);
                        EXPECT_NEAR(a[j], q1 * u + q2 * sdot * sdot, 1e-7 * limits.amax[j]);
                        EXPECT_LE(std::abs(a[j]), bounds[j].acceleration)
                            << "N=" << N << " k=" << k;
                        EXPECT_LE(std::abs(v[j]), bounds[j].velocity) << "N=" << N << " k=" << k;
                    }
                    acceleration_excess = std::max(acceleration_excess, excess(a, limits.amax));
                    velocity_excess = std::max(velocity_excess, excess(v, limits.vmax));
                }
            }
            std::printf("  N=%4d  %.4f  %.2e\n", N, acceleration_excess, velocity_excess);
            if (N == 64) {
                excess_at_64 = {acceleration_excess, velocity_excess};
            }
            if (N == 1024) {
                // First and second order in ds: a 16x finer grid must divide the excess by
                // clearly more than 1 and 16 respectively (asymptotically 16 and 256).
                EXPECT_LT(acceleration_excess, excess_at_64.acceleration / 3);
                EXPECT_LT(velocity_excess, excess_at_64.velocity / 64);
            }
        }
    }
}

// sample_at's rates are the time derivatives of its positions and velocities: integrating them
// with the trapezoid rule over a fine grid (error O(h^2) plus O(h) at the few acceleration jumps)
// reproduces the sampled values.
TEST(TimeParameterization, SampleAtRatesIntegrateToItsPositionsAndVelocities) {
    std::mt19937 rng(8);
    const SinePath path = random_path(rng, 6);
    const Limits limits = random_limits(rng, 6);
    TimeParameterizationWorkspace ws;
    const double T = run(path.sample(128), limits, ws);
    const int steps = 100000;
    const double h = T / steps;
    double p_prev[6], v_prev[6], a_prev[6], p[6], v[6], a[6];
    ws.sample_at(0.0, p_prev, v_prev, a_prev);
    double p_integrated[6], v_integrated[6];
    std::copy(p_prev, p_prev + 6, p_integrated);
    std::copy(v_prev, v_prev + 6, v_integrated);
    double worst_position = 0.0, worst_velocity = 0.0;
    for (int i = 1; i <= steps; ++i) {
        ws.sample_at(h * i, p, v, a);
        for (int j = 0; j < 6; ++j) {
            p_integrated[j] += 0.5 * h * (v_prev[j] + v[j]);
            v_integrated[j] += 0.5 * h * (a_prev[j] + a[j]);
            worst_position = std::max(worst_position, std::abs(p_integrated[j] - p[j]));
            worst_velocity =
                std::max(worst_velocity, std::abs(v_integrated[j] - v[j]) / limits.vmax[j]);
        }
        std::copy(p, p + 6, p_prev);
        std::copy(v, v + 6, v_prev);
        std::copy(a, a + 6, a_prev);
    }
    EXPECT_LT(worst_position, 1e-6);
    EXPECT_LT(worst_velocity, 1e-3);
    // At the end the motion is back at rest on the last sample.
    EXPECT_NEAR(p[0], path.value(0, 1.0), 1e-12);
    EXPECT_NEAR(v[0], 0.0, 1e-12);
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
