#pragma once
// Minimum-time, rest-to-rest parameterisation of a joint path sampled uniformly in s in [0, 1],
// under per-joint velocity and acceleration limits (TOPP-RA, first-order discretisation).
//
// Model. Samples q_k = q(s_k), s_k = k ds, ds = 1 / (N - 1). Path derivatives by finite
// differences: central inside (second order), one-sided second-order stencils at the ends
// (q' from 3 samples, q'' from 4; with N = 3 the ends reuse the middle q'', with N = 2 q' is the
// chord slope and q'' = 0). Unknowns: x_k = sdot^2 at each sample and u_k = sddot, constant on
// [s_k, s_{k+1}], so x_{k+1} = x_k + 2 ds u_k is exact kinematics. Constraints at each sample:
//   |q'_j(s_k)| sqrt(x_k) <= vmax_j  and  |q'_j(s_k) u_k + q''_j(s_k) x_k| <= amax_j,
// plus |q'_j(s_{N-1}) u_{N-2}| <= amax_j (the last sample's reported qdd), and with
// AccelerationCheck::kAtBothSegmentEnds also the left limits |q'_j u_{k-1} + q''_j x_k|.
// A backward pass computes the controllable sets [0, hi_k] exactly (u is eliminated: every pair
// of a lower and an upper bound on u yields a half-line in x); a greedy forward pass takes the
// largest admissible u. Limits hold at every sample up to rounding.
//
// Zero-inertia points. Near a reversal of joint j (|q'_j| < 2 ds |q''_j|) one side of an
// acceleration bound g u + h x <= c (g > 0) can have h > g / (2 ds): the largest reachable
// x_{k+1} would then decrease as x_k grows (explicit-Euler instability). The greedy pass then
// runs into full stops (infinite T if it happens at the last segment) and T stops being monotone
// in the limits. There that side is replaced by x_k <= c / h and x_{k+1} <= c / h, which imply
// it (c / h = amax_j / |q''_j| for the bound at the segment start). With every reachable-set map
// non-decreasing, the greedy profile is pointwise maximal among all feasible ones, so T is the
// exact optimum of this (slightly conservative) discrete model and never increases when a limit
// is raised.
//
// Between samples nothing is enforced. For the executed motion q(t) = Q(s(t)) (Q the quintic
// Hermite interpolant of q_k, q'_k, q''_k; s(t) quadratic per segment), on segment k:
//   |qdd_j(t)| <= |qdd_j(t_k)| + ds (3 |u_k| max|Q''_j| + max(x_k, x_{k+1}) max|Q'''_j|),
//   qd_j(t)^2 <= vmax_j^2 + ds^2 / 8 max|d^2 (Q'_j^2 x) / ds^2|,
// i.e. acceleration excess is first order in ds, velocity excess second order. Measured on smooth
// random 6-joint paths: acceleration up to ~80/N relative (kAtSegmentStart, worst near joint
// reversals where |u| is large) or ~15/N (kAtBothSegmentEnds); velocity up to ~150/N^2.
// Jerk is not controlled: qdd jumps at samples where u changes, and because Q matches the
// second-order finite-difference data exactly, |Q'''| reaches ~9x the path's |q'''|.
//
// Degenerate cases: a joint that does not move (q'_j = q''_j = 0 at a sample) imposes nothing
// there; a sample where no joint moves has no limit on sdot, represented by the finite cap
// kUnboundedPathSpeedSquared, so stationary stretches take a negligible (not exactly zero) time.
// A path whose samples are all equal gets T = 0, t = x = u = qd = qdd = 0. A 2-sample path that
// moves cannot be rest to rest in this model (x would be 0 on its only segment): the checked
// entry point rejects it, the hot path returns +infinity.
#include <Eigen/Core>
#include <vector>

namespace trajswarm {

// Where the acceleration limits are imposed. kAtSegmentStart is the classic first-order TOPP-RA
// scheme: at sample k with the sddot u_k of the segment that starts there (the value reported as
// qdd_k). kAtBothSegmentEnds also imposes them on the left limit at each sample (u_{k-1} with
// x_k), so both one-sided accelerations at every sample respect the limits: T is a little longer
// at coarse N (about 2-3 % at N = 64 on smooth random paths, 0.3 % at N = 512, same limit as
// N grows), inter-sample excess is several times smaller, the backward pass costs about twice as
// much.
// kAtSegmentMidpoint imposes them where the segment's acceleration is best known, at its
// midpoint: q'_m = (q_{k+1} - q_k) / ds (the chord slope, second-order accurate there),
// q''_m = (q''_k + q''_{k+1}) / 2, x_m = x_k + ds u_k, so |q'_m u_k + q''_m x_m| <= amax_j (plus
// the segment-start bound on the first segment and the left limit at the last sample). Its
// error is second order in ds where the other two are first order (one low, one high), which is
// what lets a coarse timing agree with a fine one (trajectory_export.hpp).
enum class AccelerationCheck { kAtSegmentStart, kAtBothSegmentEnds, kAtSegmentMidpoint };

// sdot^2 used where no joint constrains the path speed; sqrt = 1e100 keeps every product finite.
constexpr double kUnboundedPathSpeedSquared = 1e200;

// All buffers for time_parameterize plus its results; sized once, reused for every call.
class TimeParameterizationWorkspace {
  public:
    TimeParameterizationWorkspace() = default;
    TimeParameterizationWorkspace(int n_joints, int n_samples) { resize(n_joints, n_samples); }

    // Allocates; throws Error unless n_joints >= 1 and n_samples >= 2.
    void resize(int n_joints, int n_samples);

    int n_joints() const { return n_joints_; }
    int n_samples() const { return n_samples_; }

    // Results of the last time_parameterize call.
    double duration() const { return duration_; }
    const Eigen::VectorXd& times() const { return times_; }                  // N
    const Eigen::MatrixXd& velocities() const { return velocities_; }        // n_joints x N
    const Eigen::MatrixXd& accelerations() const { return accelerations_; }  // n_joints x N
    const Eigen::VectorXd& path_speed_squared() const { return x_; }         // sdot^2, N
    const Eigen::VectorXd& path_acceleration() const { return u_; }  // sddot per segment, N - 1
    const Eigen::MatrixXd& positions() const { return positions_; }  // copy of q
    const Eigen::MatrixXd& dq_ds() const { return dq_ds_; }          // finite-difference q'
    const Eigen::MatrixXd& d2q_ds2() const { return d2q_ds2_; }      // finite-difference q''

    // State of the timed path at time t (clamped to [0, duration()]): s(t) from the segment's
    // constant u, q(s) from the quintic Hermite interpolant of (q_k, q'_k, q''_k). At t = t_k it
    // reproduces the reported sample values up to rounding (qdd with the segment starting at k,
    // or u_{N-2} at the end). Each output is n_joints doubles; any may be nullptr. O(log N + n),
    // does not allocate.
    void sample_at(double t, double* q, double* qd, double* qdd) const;

  private:
    // One inequality g u + h x <= c (upper bound on u) or -g u + h x <= c (lower bound), g > 0.
    struct LinearConstraint {
        double g, h, c;
    };
    void build_segment_constraints(int k, const double* vmax, const double* amax);

    friend double time_parameterize(const Eigen::Ref<const Eigen::MatrixXd>& q, const double* vmax,
                                    const double* amax, TimeParameterizationWorkspace& ws,
                                    AccelerationCheck check);

    int n_joints_ = 0;
    int n_samples_ = 0;
    double ds_ = 0.0;
    double duration_ = 0.0;
    Eigen::MatrixXd positions_, dq_ds_, d2q_ds2_, velocities_, accelerations_;
    Eigen::VectorXd times_, x_, u_, controllable_hi_;
    // The upper bounds of every segment, built once by the backward pass and reused by the
    // forward pass (segment k at k * constraint_stride_; segment_upper_count_[k] of them).
    std::vector<LinearConstraint> upper_, lower_;
    std::vector<int> segment_upper_count_;
    int constraint_stride_ = 0;
    int n_upper_ = 0, n_lower_ = 0;
    double x_bound_ = 0.0;  // u-free bound on x of the segment being built
    AccelerationCheck acceleration_check_ = AccelerationCheck::kAtSegmentStart;
};

// Hot path: minimum duration T of the rest-to-rest motion along q (n_joints x N, columns are
// samples uniform in s), vmax/amax with n_joints entries each. Assumes valid, finite input;
// resizes ws (allocating) only if its size differs from q's. Results are left in ws.
double time_parameterize(const Eigen::Ref<const Eigen::MatrixXd>& q, const double* vmax,
                         const double* amax, TimeParameterizationWorkspace& ws,
                         AccelerationCheck check = AccelerationCheck::kAtSegmentStart);

// Checked entry point: throws Error naming the problem for N < 2, no joints, limit counts that do
// not match the joint count, limits that are not finite and > 0, non-finite samples, or a moving
// 2-sample path; then runs time_parameterize.
double time_parameterize_checked(const Eigen::Ref<const Eigen::MatrixXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& vmax,
                                 const Eigen::Ref<const Eigen::VectorXd>& amax,
                                 TimeParameterizationWorkspace& ws,
                                 AccelerationCheck check = AccelerationCheck::kAtSegmentStart);

}  // namespace trajswarm
