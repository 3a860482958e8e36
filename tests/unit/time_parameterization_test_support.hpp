#pragma once
// Shared by the time-parameterisation tests (test_time_parameterization*.cpp): random smooth
// joint paths with analytic derivatives and random limits (seeded by the caller), an independent
// reference of the discrete model, and the between-sample bounds of the header's interpolant.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "trajswarm/path/time_parameterization.hpp"

namespace trajswarm::test {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr AccelerationCheck kBothChecks[] = {AccelerationCheck::kAtSegmentStart,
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

inline SinePath random_path(std::mt19937& rng, int n_joints) {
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

inline Limits random_limits(std::mt19937& rng, int n_joints) {
    std::uniform_real_distribution<double> v(0.5, 3.0), a(1.0, 10.0);
    Limits limits{Eigen::VectorXd(n_joints), Eigen::VectorXd(n_joints)};
    for (int j = 0; j < n_joints; ++j) {
        limits.vmax[j] = v(rng);
        limits.amax[j] = a(rng);
    }
    return limits;
}

inline double run(const Eigen::MatrixXd& q, const Limits& limits, TimeParameterizationWorkspace& ws,
                  AccelerationCheck check = AccelerationCheck::kAtSegmentStart) {
    return time_parameterize_checked(q, limits.vmax, limits.amax, ws, check);
}

// Independent reference for the same discrete model: plain finite-difference formulas, u bounds
// by division, controllable sets by bisection instead of half-line intersection.
inline double reference_duration(const Eigen::MatrixXd& q, const Limits& limits,
                                 AccelerationCheck check) {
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
inline double excess(const double* values, const Eigen::VectorXd& limits) {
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

inline SegmentQuintic segment_quintic(const TimeParameterizationWorkspace& ws, int j, int k) {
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
inline SegmentBounds between_sample_bounds(const Limits& limits,
                                           const TimeParameterizationWorkspace& ws, int j, int k) {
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

}  // namespace trajswarm::test
