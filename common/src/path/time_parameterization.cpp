#include "trajswarm/path/time_parameterization.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

namespace {

// Below this a rounded product may be subnormal, and its relative error unbounded.
constexpr double kMinNormalProduct = 0x1p-1000;

}  // namespace

void TimeParameterizationWorkspace::resize(int n_joints, int n_samples) {
    if (n_joints < 1) {
        throw Error("time parameterisation: need at least 1 joint, got " +
                    std::to_string(n_joints));
    }
    if (n_samples < 2) {
        throw Error("time parameterisation: need at least 2 path samples, got " +
                    std::to_string(n_samples));
    }
    n_joints_ = n_joints;
    n_samples_ = n_samples;
    ds_ = 1.0 / (n_samples - 1);
    duration_ = 0.0;
    positions_.setZero(n_joints, n_samples);
    dq_ds_.setZero(n_joints, n_samples);
    d2q_ds2_.setZero(n_joints, n_samples);
    velocities_.setZero(n_joints, n_samples);
    accelerations_.setZero(n_joints, n_samples);
    times_.setZero(n_samples);
    x_.setZero(n_samples);
    u_.setZero(n_samples - 1);
    controllable_hi_.setZero(n_samples);
    // Per segment: one upper and one lower bound per joint at each of (at most) two samples, plus
    // the bounds that keep x_{k+1} inside [0, hi_{k+1}].
    constraint_stride_ = 3 * n_joints + 1;
    upper_.resize(static_cast<std::size_t>(constraint_stride_) * (n_samples - 1));
    lower_.resize(static_cast<std::size_t>(constraint_stride_));
    segment_upper_count_.assign(static_cast<std::size_t>(n_samples - 1), 0);
}

// Collects the constraints on (x_k, u_k) of segment k. Every acceleration bound adds one upper
// and one lower bound at the same index, so pairing equal indices yields nothing (alpha <= 0).
// The upper bounds go to segment k's slots of upper_, the lower ones to the shared lower_.
void TimeParameterizationWorkspace::build_segment_constraints(int k, const double* vmax,
                                                              const double* amax) {
    LinearConstraint* const upper =
        upper_.data() + static_cast<std::size_t>(k) * constraint_stride_;
    n_upper_ = 0;
    n_lower_ = 0;
    double x_bound = kUnboundedPathSpeedSquared;
    const double two_ds = 2.0 * ds_;
    // |g u + h x| <= c.
    auto add_acceleration_bound = [&](double g, double h, double c) {
        if (g == 0.0) {
            const double abs_h = std::abs(h);
            if (c < x_bound * abs_h) {
                x_bound = c / abs_h;
            }
            return;
        }
        const double abs_g = std::abs(g);
        const double signed_h = g > 0.0 ? h : -h;
        if (two_ds * signed_h > abs_g) {
            // Near a reversal of the joint the upper bound would make the reachable x_{k+1}
            // decrease as x_k grows (explicit-Euler instability at a zero-inertia point), which
            // breaks the optimality of the greedy forward pass (it runs into full stops, and T
            // is no longer monotone in the limits). Replace it by x_k <= c / h and
            // x_{k+1} <= c / h, which imply it.
            const double x_zero_inertia = std::min(c / signed_h, kUnboundedPathSpeedSquared);
            x_bound = std::min(x_bound, x_zero_inertia);
            upper[n_upper_++] = {two_ds, 1.0, x_zero_inertia};
        } else {
            upper[n_upper_++] = {abs_g, signed_h, c};
        }
        lower_[n_lower_++] = {abs_g, -signed_h, c};
    };
    const bool last = k == n_samples_ - 2;
    for (int j = 0; j < n_joints_; ++j) {
        const double a = dq_ds_(j, k);
        const double a2 = a * a;
        const double v2 = vmax[j] * vmax[j];
        if (v2 < x_bound * a2) {
            x_bound = v2 / a2;
        }
        if (acceleration_check_ == AccelerationCheck::kAtSegmentMidpoint) {
            const double slope = (positions_(j, k + 1) - positions_(j, k)) / ds_;
            const double curvature = 0.5 * (d2q_ds2_(j, k) + d2q_ds2_(j, k + 1));
            add_acceleration_bound(slope + ds_ * curvature, curvature, amax[j]);
            if (k == 0)
                add_acceleration_bound(a, d2q_ds2_(j, k), amax[j]);
        } else {
            add_acceleration_bound(a, d2q_ds2_(j, k), amax[j]);
        }
        if (last) {
            // Left limit at the last sample, where x = 0.
            add_acceleration_bound(dq_ds_(j, k + 1), 0.0, amax[j]);
        } else if (acceleration_check_ == AccelerationCheck::kAtBothSegmentEnds) {
            // Left limit at sample k + 1: q'_{k+1} u_k + q''_{k+1} (x_k + 2 ds u_k).
            const double b = d2q_ds2_(j, k + 1);
            add_acceleration_bound(dq_ds_(j, k + 1) + two_ds * b, b, amax[j]);
        }
    }
    // 0 <= x + 2 ds u <= hi_{k+1}.
    upper[n_upper_++] = {two_ds, 1.0, controllable_hi_[k + 1]};
    lower_[n_lower_++] = {two_ds, -1.0, 0.0};
    x_bound_ = x_bound;
    segment_upper_count_[static_cast<std::size_t>(k)] = n_upper_;
}

double time_parameterize(const Eigen::Ref<const Eigen::MatrixXd>& q, const double* vmax,
                         const double* amax, TimeParameterizationWorkspace& ws,
                         AccelerationCheck check) {
    const int n = static_cast<int>(q.rows());
    const int N = static_cast<int>(q.cols());
    if (ws.n_joints_ != n || ws.n_samples_ != N) {
        ws.resize(n, N);
    }
    ws.positions_ = q;
    ws.acceleration_check_ = check;
    const double ds = ws.ds_;
    const double two_ds = 2.0 * ds;
    const double inv_2ds = 0.5 / ds;
    const double inv_ds2 = 1.0 / (ds * ds);

    // Finite differences written in terms of sample differences so that a joint that does not
    // move gets exactly zero derivatives.
    bool moves = false;
    for (int j = 0; j < n; ++j) {
        auto d = [&](int k) { return q(j, k + 1) - q(j, k); };
        for (int k = 0; k + 1 < N; ++k) {
            moves = moves || d(k) != 0.0;
        }
        if (N == 2) {
            ws.dq_ds_(j, 0) = ws.dq_ds_(j, 1) = d(0) / ds;
            ws.d2q_ds2_(j, 0) = ws.d2q_ds2_(j, 1) = 0.0;
            continue;
        }
        for (int k = 1; k + 1 < N; ++k) {
            ws.dq_ds_(j, k) = (d(k - 1) + d(k)) * inv_2ds;
            ws.d2q_ds2_(j, k) = (d(k) - d(k - 1)) * inv_ds2;
        }
        ws.dq_ds_(j, 0) = (3.0 * d(0) - d(1)) * inv_2ds;
        ws.dq_ds_(j, N - 1) = (3.0 * d(N - 2) - d(N - 3)) * inv_2ds;
        if (N >= 4) {
            ws.d2q_ds2_(j, 0) = (-2.0 * d(0) + 3.0 * d(1) - d(2)) * inv_ds2;
            ws.d2q_ds2_(j, N - 1) = (2.0 * d(N - 2) - 3.0 * d(N - 3) + d(N - 4)) * inv_ds2;
        } else {
            ws.d2q_ds2_(j, 0) = ws.d2q_ds2_(j, 2) = ws.d2q_ds2_(j, 1);
        }
    }

    if (!moves) {
        ws.times_.setZero();
        ws.x_.setZero();
        ws.u_.setZero();
        ws.controllable_hi_.setZero();
        ws.velocities_.setZero();
        ws.accelerations_.setZero();
        ws.duration_ = 0.0;
        return 0.0;
    }

    // Backward pass: hi_k = largest x_k from which some admissible u_k lands in [0, hi_{k+1}].
    // Eliminating u: lower(x) <= u <= upper(x) is feasible iff every (lower, upper) pair is, and
    // each pair is a half-line alpha x <= beta with beta >= 0 (x = 0, u = 0 is always feasible).
    ws.controllable_hi_[N - 1] = 0.0;
    for (int k = N - 2; k >= 0; --k) {
        ws.build_segment_constraints(k, vmax, amax);
        const TimeParameterizationWorkspace::LinearConstraint* upper =
            ws.upper_.data() + static_cast<std::size_t>(k) * ws.constraint_stride_;
        // Pairs of equal index give alpha <= 0 and are skipped by the sign test; so are those
        // whose beta / alpha is certainly not below hi (it would not change the minimum), which
        // saves most divisions: with p = hi alpha rounded, beta > p (1 + 2^-50) rounded implies
        // beta / alpha > hi exactly, hence also once rounded (p normal).
        double hi = ws.x_bound_;
        for (int m = 0; m < ws.n_upper_; ++m) {
            const auto& up = upper[m];
            for (int l = 0; l < ws.n_lower_; ++l) {
                const auto& lo = ws.lower_[l];
                const double alpha = up.g * lo.h + lo.g * up.h;
                if (!(alpha > 0.0))
                    continue;  // the bound would be kUnboundedPathSpeedSquared >= hi
                const double beta = lo.g * up.c + up.g * lo.c;
                const double above = hi * alpha * (1.0 + 0x1p-50);
                if (beta > above && above >= kMinNormalProduct)
                    continue;
                hi = std::min(hi, beta / alpha);
            }
        }
        ws.controllable_hi_[k] = hi;
    }

    // Forward pass: from x_0 = 0 take the largest u that respects the limits at sample k and
    // keeps x_{k+1} controllable (the upper bounds the backward pass built for the segment).
    ws.x_[0] = 0.0;
    for (int k = 0; k + 1 < N; ++k) {
        const TimeParameterizationWorkspace::LinearConstraint* upper =
            ws.upper_.data() + static_cast<std::size_t>(k) * ws.constraint_stride_;
        const int n_upper = ws.segment_upper_count_[static_cast<std::size_t>(k)];
        const double x = ws.x_[k];
        const double hi_next = ws.controllable_hi_[k + 1];
        // The landing bound (last upper) is applied as x_{k+1} = hi_{k+1} directly: computing
        // x + 2 ds u would cancel catastrophically after a stationary stretch (x ~ 1e200).
        double u = (hi_next - x) * inv_2ds;
        bool lands_on_hi = true;
        for (int m = 0; m + 1 < n_upper; ++m) {
            const auto& up = upper[m];
            // As in the backward pass, divide only where the bound can be below u: with
            // p = u g rounded, num > p + |p| 2^-50 (rounded) implies num / g > u exactly.
            const double numerator = up.c - up.h * x;
            const double product = u * up.g;
            const double above = product + std::abs(product) * 0x1p-50;
            if (numerator > above && (u == 0.0 || std::abs(product) >= kMinNormalProduct))
                continue;
            const double bound = numerator / up.g;
            if (bound < u) {
                u = bound;
                lands_on_hi = false;
            }
        }
        double x_next = lands_on_hi ? hi_next : std::min(hi_next, x + two_ds * u);
        if (x_next < 0.0) {
            x_next = 0.0;
            u = -x * inv_2ds;
        }
        ws.u_[k] = u;
        ws.x_[k + 1] = x_next;
    }

    ws.times_[0] = 0.0;
    for (int k = 0; k + 1 < N; ++k) {
        const double speed_sum = std::sqrt(ws.x_[k]) + std::sqrt(ws.x_[k + 1]);
        const double dt =
            speed_sum > 0.0 ? two_ds / speed_sum : std::numeric_limits<double>::infinity();
        ws.times_[k + 1] = ws.times_[k] + dt;
    }
    for (int k = 0; k < N; ++k) {
        const double sdot = std::sqrt(ws.x_[k]);
        const double u = ws.u_[std::min(k, N - 2)];
        for (int j = 0; j < n; ++j) {
            ws.velocities_(j, k) = ws.dq_ds_(j, k) * sdot;
            ws.accelerations_(j, k) = ws.dq_ds_(j, k) * u + ws.d2q_ds2_(j, k) * ws.x_[k];
        }
    }
    ws.duration_ = ws.times_[N - 1];
    return ws.duration_;
}

double time_parameterize_checked(const Eigen::Ref<const Eigen::MatrixXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& vmax,
                                 const Eigen::Ref<const Eigen::VectorXd>& amax,
                                 TimeParameterizationWorkspace& ws, AccelerationCheck check) {
    const Eigen::Index n = q.rows();
    const Eigen::Index N = q.cols();
    if (N < 2) {
        throw Error("time_parameterize: need at least 2 path samples, got " + std::to_string(N));
    }
    if (n < 1) {
        throw Error("time_parameterize: path has no joints (0 rows)");
    }
    if (vmax.size() != n) {
        throw Error("time_parameterize: " + std::to_string(vmax.size()) + " velocity limits for " +
                    std::to_string(n) + " joints");
    }
    if (amax.size() != n) {
        throw Error("time_parameterize: " + std::to_string(amax.size()) +
                    " acceleration limits for " + std::to_string(n) + " joints");
    }
    for (Eigen::Index j = 0; j < n; ++j) {
        if (!std::isfinite(vmax[j]) || !(vmax[j] > 0.0)) {
            throw Error("time_parameterize: velocity limit of joint " + std::to_string(j) + " is " +
                        std::to_string(vmax[j]) + ", must be finite and > 0");
        }
        if (!std::isfinite(amax[j]) || !(amax[j] > 0.0)) {
            throw Error("time_parameterize: acceleration limit of joint " + std::to_string(j) +
                        " is " + std::to_string(amax[j]) + ", must be finite and > 0");
        }
    }
    for (Eigen::Index k = 0; k < N; ++k) {
        for (Eigen::Index j = 0; j < n; ++j) {
            if (!std::isfinite(q(j, k))) {
                throw Error("time_parameterize: path sample " + std::to_string(k) + " of joint " +
                            std::to_string(j) + " is not finite");
            }
        }
    }
    if (N == 2 && q.col(0) != q.col(1)) {
        throw Error(
            "time_parameterize: a moving path needs at least 3 samples to start and end at rest "
            "(with 2 samples the only segment would have zero path speed)");
    }
    return time_parameterize(q, vmax.data(), amax.data(), ws, check);
}

namespace {

// Quintic Hermite in sigma in [0, 1] on segment k matching value, slope and curvature at both
// ends; outputs the value and the first two derivatives in s.
void hermite(const Eigen::MatrixXd& positions, const Eigen::MatrixXd& dq_ds,
             const Eigen::MatrixXd& d2q_ds2, double ds, int j, int k, double sigma, double& value,
             double& first, double& second) {
    const double ds2 = ds * ds;
    const double p0 = positions(j, k);
    const double dp = positions(j, k + 1) - p0;
    const double m0 = dq_ds(j, k) * ds;
    const double m1 = dq_ds(j, k + 1) * ds;
    const double c0 = d2q_ds2(j, k) * ds2;
    const double c1 = d2q_ds2(j, k + 1) * ds2;
    const double a3 = 10.0 * dp - 6.0 * m0 - 4.0 * m1 - 1.5 * c0 + 0.5 * c1;
    const double a4 = -15.0 * dp + 8.0 * m0 + 7.0 * m1 + 1.5 * c0 - c1;
    const double a5 = 6.0 * dp - 3.0 * m0 - 3.0 * m1 - 0.5 * c0 + 0.5 * c1;
    const double s = sigma;
    // Written as sample value + correction so that sigma = 0 reproduces the samples exactly.
    value = p0 + s * (m0 + s * (0.5 * c0 + s * (a3 + s * (a4 + s * a5))));
    first = dq_ds(j, k) + s * (c0 + s * (3.0 * a3 + s * (4.0 * a4 + s * 5.0 * a5))) / ds;
    second = d2q_ds2(j, k) + s * (6.0 * a3 + s * (12.0 * a4 + s * 20.0 * a5)) / ds2;
}

}  // namespace

void TimeParameterizationWorkspace::sample_at(double t, double* q, double* qd, double* qdd) const {
    const int N = n_samples_;
    t = std::clamp(t, 0.0, duration_);
    // Last segment start t_k <= t; zero-length (stationary) segments are skipped naturally.
    const double* begin = times_.data();
    int k = static_cast<int>(std::upper_bound(begin, begin + (N - 1), t) - begin) - 1;
    k = std::clamp(k, 0, N - 2);
    const double tau = t - times_[k];
    const double u = u_[k];
    const double sdot_k = std::sqrt(x_[k]);
    const double sdot = std::max(0.0, sdot_k + u * tau);
    const double sigma = std::clamp((sdot_k * tau + 0.5 * u * tau * tau) / ds_, 0.0, 1.0);
    for (int j = 0; j < n_joints_; ++j) {
        double value, dq_ds, d2q_ds2;
        hermite(positions_, dq_ds_, d2q_ds2_, ds_, j, k, sigma, value, dq_ds, d2q_ds2);
        if (q != nullptr) {
            q[j] = value;
        }
        if (qd != nullptr) {
            qd[j] = dq_ds * sdot;
        }
        if (qdd != nullptr) {
            qdd[j] = dq_ds * u + d2q_ds2 * sdot * sdot;
        }
    }
}

}  // namespace trajswarm
