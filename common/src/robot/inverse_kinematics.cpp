#include "trajswarm/robot/inverse_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajswarm/core/error.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// Slack on joint limits so that a configuration exactly at a limit survives the round trip.
constexpr double kLimitSlack = 1e-10;

// Wraps into [-pi, pi]; the angles here are sums of a few atan2 results, so a loop of one or two
// steps is cheaper than std::remainder.
double wrap_angle(double a) {
    while (a > M_PI)
        a -= kTwoPi;
    while (a < -M_PI)
        a += kTwoPi;
    return a;
}

// An angle carried as its cosine and sine, so that sums of atan2 results need no sin/cos calls.
struct CosSin {
    double c = 1, s = 0;
    // The direction of (x, y), exactly as std::atan2(y, x) sees it (including signed zeros).
    static CosSin of(double y, double x) {
        const double n = std::sqrt(x * x + y * y);
        if (n == 0)
            return {std::copysign(1.0, x), std::copysign(0.0, y)};
        return {x / n, y / n};
    }
    CosSin operator-(const CosSin& o) const { return {c * o.c + s * o.s, s * o.c - c * o.s}; }
    CosSin operator+(const CosSin& o) const { return {c * o.c - s * o.s, s * o.c + c * o.s}; }
};

// r * RotZ(angle) given the angle's cosine and sine: only the first two columns change.
Eigen::Matrix3d times_rot_z(const Eigen::Matrix3d& r, double c, double s) {
    Eigen::Matrix3d out;
    out.col(0) = c * r.col(0) + s * r.col(1);
    out.col(1) = c * r.col(1) - s * r.col(0);
    out.col(2) = r.col(2);
    return out;
}

// Rodrigues: v rotated about unit `axis` by the angle whose cosine and sine are c, s.
Eigen::Vector3d rotate(const Eigen::Vector3d& axis, double c, double s, const Eigen::Vector3d& v) {
    return v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c));
}

// The in-limit 2*pi equivalent of angle nearest `reference`; false if none is in limits.
bool representative(double angle, const JointLimits& limits, double reference, double& out) {
    double v = angle + kTwoPi * std::nearbyint((reference - angle) * (1.0 / kTwoPi));
    // The in-limit equivalents are contiguous: step towards the range until inside or past it.
    while (v > limits.upper + kLimitSlack)
        v -= kTwoPi;
    while (v < limits.lower - kLimitSlack)
        v += kTwoPi;
    if (v > limits.upper + kLimitSlack)
        return false;
    out = std::min(std::max(v, limits.lower), limits.upper);
    return true;
}

// Closest points of two lines p + s*u and q + t*v (unit directions); false if parallel.
bool closest_points(const Eigen::Vector3d& p, const Eigen::Vector3d& u, const Eigen::Vector3d& q,
                    const Eigen::Vector3d& v, Eigen::Vector3d& on_first,
                    Eigen::Vector3d& on_second) {
    const double b = u.dot(v);
    const double denom = 1.0 - b * b;
    if (denom < 1e-12)
        return false;
    const Eigen::Vector3d w = p - q;
    const double d = u.dot(w), e = v.dot(w);
    const double s = (b * e - d) / denom;
    const double t = (e - b * d) / denom;
    on_first = p + s * u;
    on_second = q + t * v;
    return true;
}

struct RawSolution {
    IkSolution solution;
    bool valid = false;
};

}  // namespace

std::string IkBranch::to_string() const {
    return std::string(back() ? "back" : "front") + "-" + (elbow_down() ? "down" : "up") + "-" +
           (wrist_flip() ? "flip" : "noflip");
}

IkBranch IkBranch::from_string(const std::string& label) {
    for (std::uint8_t bits = 0; bits < 8; ++bits) {
        IkBranch b{bits};
        if (b.to_string() == label)
            return b;
    }
    throw Error("unknown IK branch '" + label +
                "': expected shoulder-elbow-wrist such as 'front-up-noflip' or 'back-down-flip'");
}

InverseKinematics::InverseKinematics(const RobotModel& model) : model_(&model) {
    if (model.dof() != 6) {
        throw Error("inverse kinematics: closed form needs 6 joints, the chain has " +
                    std::to_string(model.dof()));
    }
    KinematicsData data(model);
    const double zero[6] = {0, 0, 0, 0, 0, 0};
    forward_kinematics(model, zero, data);
    auto axis = [&](int j) -> Eigen::Vector3d { return data.frames[j].rotation.col(2); };
    auto point = [&](int j) -> Eigen::Vector3d { return data.frames[j].translation; };

    double scale = 0;
    for (int j = 1; j <= 6; ++j)
        scale += (point(j) - point(j - 1)).norm();
    scale += (data.flange.translation - point(6)).norm();
    const double length_tol = 1e-9 * std::max(1.0, scale);
    const double angle_tol = 1e-9;

    // Spherical wrist: axes 4, 5, 6 meet at one point.
    Eigen::Vector3d a45, b45, a56, b56;
    if (!closest_points(point(4), axis(4), point(5), axis(5), a45, b45)) {
        throw Error("inverse kinematics: axes 4 and 5 are parallel; no spherical wrist");
    }
    if (!closest_points(point(5), axis(5), point(6), axis(6), a56, b56)) {
        throw Error("inverse kinematics: axes 5 and 6 are parallel; no spherical wrist");
    }
    if ((a45 - b45).norm() > length_tol || (a56 - b56).norm() > length_tol ||
        (a45 - a56).norm() > length_tol) {
        throw Error(
            "inverse kinematics: axes 4, 5 and 6 do not meet at one point (no spherical "
            "wrist); this chain has no closed-form solution here");
    }
    const Eigen::Vector3d wrist = (a45 + b45 + a56 + b56) / 4.0;
    wrist_in_flange_ = data.flange.inverse() * wrist;

    // Arm: axis 1 perpendicular to axis 2, axis 2 parallel to axis 3.
    ez_ = axis(1);
    ey_ = axis(2);
    if (std::abs(ez_.dot(ey_)) > angle_tol) {
        throw Error("inverse kinematics: axis 2 is not perpendicular to axis 1");
    }
    if (ez_.cross(ey_).norm() < 0.5) {
        throw Error("inverse kinematics: axis 2 is parallel to axis 1");
    }
    if (ey_.cross(axis(3)).norm() > angle_tol) {
        throw Error("inverse kinematics: axis 3 is not parallel to axis 2");
    }
    axis3_sign_ = ey_.dot(axis(3)) > 0 ? 1.0 : -1.0;
    ex_ = ey_.cross(ez_);
    origin_ = point(1);
    auto coords = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector3d d = p - origin_;
        return Eigen::Vector3d(d.dot(ex_), d.dot(ey_), d.dot(ez_));
    };
    const Eigen::Vector3d s = coords(point(2)), e = coords(point(3)), w = coords(wrist);
    shoulder_x_ = s.x();
    shoulder_z_ = s.z();
    geometry_.shoulder_offset = s.x();
    geometry_.shoulder_height = s.z();
    geometry_.lateral_offset = w.y();
    geometry_.upper_arm = std::hypot(e.x() - s.x(), e.z() - s.z());
    geometry_.forearm = std::hypot(w.x() - e.x(), w.z() - e.z());
    geometry_.wrist_to_flange = wrist_in_flange_.norm();
    if (geometry_.upper_arm < length_tol || geometry_.forearm < length_tol) {
        throw Error("inverse kinematics: zero upper-arm or forearm length");
    }
    elbow_angle0_ = std::atan2(e.z() - s.z(), e.x() - s.x());
    forearm_angle0_ = std::atan2(w.z() - e.z(), w.x() - e.x()) - elbow_angle0_;

    // Wrist axes in the aligned frame 3 with q4 = q5 = q6 = 0 (product of exponentials).
    const Eigen::Matrix3d o4 = model.aligned_origin(3).rotation;
    const Eigen::Matrix3d o5 = model.aligned_origin(4).rotation;
    const Eigen::Matrix3d o6 = model.aligned_origin(5).rotation;
    k4_ = o4.col(2);
    k5_ = (o4 * o5).col(2);
    k6_ = (o4 * o5 * o6).col(2);
    wrist_rest_ = o4 * o5 * o6 * model.aligned_tip().rotation;
    elbow_angle0_cos_ = std::cos(elbow_angle0_);
    elbow_angle0_sin_ = std::sin(elbow_angle0_);
    forearm_angle0_cos_ = std::cos(forearm_angle0_);
    forearm_angle0_sin_ = std::sin(forearm_angle0_);
    k4_dot_k5_ = k4_.dot(k5_);
    k5_dot_k6_ = k5_.dot(k6_);
    k45_cross_ = k4_.cross(k5_);
    k45_cross_sq_ = k45_cross_.squaredNorm();
    k6_off_k5_ = k6_ - k5_ * k5_dot_k6_;
    if (k6_off_k5_.norm() < 1e-9)
        throw Error("inverse kinematics: axes 5 and 6 are parallel");
    k6_normal_ = (k5_ - k6_ * k5_dot_k6_);
    if (k6_normal_.norm() < 1e-6)
        k6_normal_ = k4_ - k6_ * k6_.dot(k4_);
    k6_normal_.normalize();
    orthogonal_wrist_ = std::abs(k4_dot_k5_) < 1e-12 && std::abs(k5_dot_k6_) < 1e-12 &&
                        k4_.cross(k6_).norm() < 1e-12;
}

int InverseKinematics::solve_raw(const Transform& flange, std::array<IkSolution, 8>& raw_out,
                                 int wanted) const {
    // Returns a bitmask of valid branches; raw_out[b] holds branch b.
    const RobotModel& model = *model_;
    const Eigen::Vector3d wrist = flange * wrist_in_flange_;
    const Eigen::Vector3d d = wrist - origin_;
    const double wx = d.dot(ex_), wy = d.dot(ey_), h = d.dot(ez_);
    const double b = geometry_.lateral_offset;
    const double l2 = geometry_.upper_arm, l3 = geometry_.forearm;
    const double scale = l2 + l3 + std::abs(shoulder_x_) + std::abs(b);
    const double radial_sq = wx * wx + wy * wy - b * b;
    if (radial_sq < -1e-12 * scale * scale)
        return 0;
    const double rho_abs = std::sqrt(std::max(0.0, radial_sq));
    const double azimuth = std::atan2(wy, wx);
    const CosSin azimuth_cs = CosSin::of(wy, wx);
    // The target rotation with the wrist's fixed part removed, shared by every branch.
    const Eigen::Matrix3d target = flange.rotation * wrist_rest_.transpose();
    int valid = 0;
    for (int back = 0; back < 2; ++back) {
        // Branch bits: 1 shoulder, 2 elbow, 4 wrist; skip arm solutions nobody asked for.
        if (!(wanted & (back ? 0xAA : 0x55)))
            continue;
        const double rho = back ? -rho_abs : rho_abs;
        const CosSin q1_cs = azimuth_cs - CosSin::of(b, rho);
        // With no lateral offset (b = +-0, most arms) atan2(b, rho) is +-0 or +-pi exactly
        // (C99 Annex F), so the library call is skipped without changing a bit.
        const double shoulder_angle =
            b == 0.0 ? (std::signbit(rho) ? std::copysign(M_PI, b) : std::copysign(0.0, b))
                     : std::atan2(b, rho);
        const double q1 = wrap_angle(azimuth - shoulder_angle);
        const double px = rho - shoulder_x_, pz = h - shoulder_z_;
        const double dist_sq = px * px + pz * pz;
        double cos_gamma = (dist_sq - l2 * l2 - l3 * l3) / (2.0 * l2 * l3);
        if (std::abs(cos_gamma) > 1.0 + 1e-12)
            continue;
        cos_gamma = std::min(1.0, std::max(-1.0, cos_gamma));
        const double sin_gamma_abs = std::sqrt(std::max(0.0, 1.0 - cos_gamma * cos_gamma));
        const double gamma_abs = std::acos(cos_gamma);
        const double phi = std::atan2(pz, px);
        const CosSin elbow0_minus_phi =
            CosSin{elbow_angle0_cos_, elbow_angle0_sin_} - CosSin::of(pz, px);
        const Eigen::Matrix3d r1 = times_rot_z(model.aligned_origin(0).rotation, q1_cs.c, q1_cs.s);
        for (int down = 0; down < 2; ++down) {
            const int arm_bits = back | (down << 1);
            if (!(wanted & ((1 << arm_bits) | (1 << (arm_bits | 4)))))
                continue;
            // Elbow above the shoulder-wrist line: gamma < 0 in front, > 0 behind.
            const bool negative_gamma = (back == 0) == (down == 0);
            const double gamma = negative_gamma ? -gamma_abs : gamma_abs;
            const double sin_gamma = negative_gamma ? -sin_gamma_abs : sin_gamma_abs;
            const double delta_y = l3 * sin_gamma, delta_x = l2 + l3 * cos_gamma;
            const double alpha = phi - std::atan2(delta_y, delta_x);
            const double q2 = wrap_angle(elbow_angle0_ - alpha);
            const double q3 = wrap_angle(axis3_sign_ * (forearm_angle0_ - gamma));
            const CosSin q2_cs = elbow0_minus_phi + CosSin::of(delta_y, delta_x);
            CosSin q3_cs =
                CosSin{forearm_angle0_cos_, forearm_angle0_sin_} - CosSin{cos_gamma, sin_gamma};
            q3_cs.s *= axis3_sign_;
            const Eigen::Matrix3d r2 =
                times_rot_z(r1 * model.aligned_origin(1).rotation, q2_cs.c, q2_cs.s);
            const Eigen::Matrix3d r3 =
                times_rot_z(r2 * model.aligned_origin(2).rotation, q3_cs.c, q3_cs.s);
            const Eigen::Matrix3d g = r3.transpose() * target;

            // Subproblem 2: Rot(k4, q4) Rot(k5, q5) k6 = g k6.
            const Eigen::Vector3d q = g * k6_;
            const double c12 = k4_dot_k5_;
            const double denom = c12 * c12 - 1.0;
            const double k4q = k4_.dot(q);
            const double a = (c12 * k5_dot_k6_ - k4q) / denom;
            const double bb = (c12 * k4q - k5_dot_k6_) / denom;
            const double g_sq = (1.0 - a * a - bb * bb - 2.0 * a * bb * c12) / k45_cross_sq_;
            if (g_sq < -1e-12)
                continue;
            const double g_abs = std::sqrt(std::max(0.0, g_sq));
            const Eigen::Vector3d q_off_k4 = q - k4_ * k4q;
            const Eigen::Vector3d gv = g * k6_normal_;
            std::array<double, 3> wrist_angles[2];
            std::array<CosSin, 3> wrist_trig[2];
            for (int sign = 0; sign < 2; ++sign) {
                if (sign == 1 && orthogonal_wrist_) {
                    // Middle axis normal to the outer ones, outer ones aligned at rest:
                    // (q4, q5, q6) and (q4 + pi, -q5, q6 + pi) give the same rotation.
                    const auto& w0 = wrist_angles[0];
                    wrist_angles[1] = {wrap_angle(w0[0] + M_PI), -w0[1], wrap_angle(w0[2] + M_PI)};
                    const auto& t0 = wrist_trig[0];
                    wrist_trig[1] = {CosSin{-t0[0].c, -t0[0].s}, CosSin{t0[1].c, -t0[1].s},
                                     CosSin{-t0[2].c, -t0[2].s}};
                    break;
                }
                const Eigen::Vector3d c = a * k4_ + bb * k5_ + (sign ? -g_abs : g_abs) * k45_cross_;
                // q5 takes k6 onto c about k5; q4 takes c onto q about k4 (subproblem 1 each).
                const Eigen::Vector3d c_off_k5 = c - k5_ * k5_.dot(c);
                const double s5 = k5_.dot(k6_off_k5_.cross(c_off_k5)),
                             c5 = k6_off_k5_.dot(c_off_k5);
                const Eigen::Vector3d c_off_k4 = c - k4_ * k4_.dot(c);
                const double s4 = k4_.dot(c_off_k4.cross(q_off_k4)), c4 = c_off_k4.dot(q_off_k4);
                const double n5 = std::sqrt(s5 * s5 + c5 * c5), n4 = std::sqrt(s4 * s4 + c4 * c4);
                // q6: Rot(k6, q6) v = Rot(k5, -q5) Rot(k4, -q4) g v for v normal to k6.
                const Eigen::Vector3d w4 =
                    rotate(k4_, n4 > 0 ? c4 / n4 : 1.0, n4 > 0 ? -s4 / n4 : 0.0, gv);
                const Eigen::Vector3d w =
                    rotate(k5_, n5 > 0 ? c5 / n5 : 1.0, n5 > 0 ? -s5 / n5 : 0.0, w4);
                const Eigen::Vector3d w_off_k6 = w - k6_ * k6_.dot(w);
                const double y6 = k6_.dot(k6_normal_.cross(w_off_k6)),
                             x6 = k6_normal_.dot(w_off_k6);
                wrist_angles[sign] = {std::atan2(s4, c4), std::atan2(s5, c5), std::atan2(y6, x6)};
                wrist_trig[sign] = {CosSin::of(s4, c4), CosSin::of(s5, c5), CosSin::of(y6, x6)};
            }
            // noflip is the solution with the larger q5 (q5 >= 0 for orthogonal wrists).
            const int noflip_index = wrist_angles[0][1] >= wrist_angles[1][1] ? 0 : 1;
            for (int flip = 0; flip < 2; ++flip) {
                if (!(wanted & (1 << (arm_bits | (flip << 2)))))
                    continue;
                const int wrist = flip ? 1 - noflip_index : noflip_index;
                const auto& wa = wrist_angles[wrist];
                const auto& wt = wrist_trig[wrist];
                const int bits = back | (down << 1) | (flip << 2);
                IkSolution& s = raw_out[bits];
                s.branch.bits = static_cast<std::uint8_t>(bits);
                s.joints = {q1, q2, q3, wa[0], wa[1], wa[2]};
                s.trig.cos = {q1_cs.c, q2_cs.c, q3_cs.c, wt[0].c, wt[1].c, wt[2].c};
                s.trig.sin = {q1_cs.s, q2_cs.s, q3_cs.s, wt[0].s, wt[1].s, wt[2].s};
                valid |= 1 << bits;
            }
        }
    }
    return valid;
}

int InverseKinematics::solve(const Transform& flange, IkSolutionSet& out) const {
    std::array<IkSolution, 8> raw;
    const int valid = solve_raw(flange, raw);
    out.count = 0;
    const auto& limits = model_->limits();
    for (int bits = 0; bits < 8; ++bits) {
        if (!(valid & (1 << bits)))
            continue;
        IkSolution s = raw[bits];
        bool ok = true;
        for (int j = 0; j < 6 && ok; ++j)
            ok = representative(raw[bits].joints[j], limits[j], 0.0, s.joints[j]);
        if (!ok)
            continue;
        // Singular poses make two branches coincide; list each configuration once.
        bool duplicate = false;
        for (int k = 0; k < out.count && !duplicate; ++k) {
            double diff = 0;
            for (int j = 0; j < 6; ++j)
                diff = std::max(diff, std::abs(out.solutions[k].joints[j] - s.joints[j]));
            duplicate = diff < 1e-12;
        }
        if (!duplicate)
            out.solutions[out.count++] = s;
    }
    return out.count;
}

IkNearest InverseKinematics::nearest(const Transform& flange, const double* reference,
                                     int wanted) const {
    std::array<IkSolution, 8> raw;
    const int valid = solve_raw(flange, raw, wanted) & wanted;
    const auto& limits = model_->limits();
    IkNearest out;
    double best = std::numeric_limits<double>::infinity();
    for (int bits = 0; bits < 8; ++bits) {
        if (!(valid & (1 << bits)))
            continue;
        Joints q;
        double dist = 0;
        bool ok = true;
        for (int j = 0; j < kArmJoints && ok; ++j) {
            ok = representative(raw[bits].joints[j], limits[j], reference[j], q[j]);
            dist += (q[j] - reference[j]) * (q[j] - reference[j]);
        }
        if (!ok)
            out.outside_limits = true;
        if (!ok || !(dist < best))
            continue;
        best = dist;
        out.found = true;
        out.joints = q;
        out.branch.bits = static_cast<std::uint8_t>(bits);
    }
    if (out.found)
        out.outside_limits = false;
    return out;
}

IkNearest InverseKinematics::solve_nearest(const Transform& flange, const Joints& reference) const {
    return nearest(flange, reference.data(), 0xFF);
}

IkNearest InverseKinematics::solve_nearest(const Transform& flange, const Joints& reference,
                                           IkBranch only_branch) const {
    return nearest(flange, reference.data(), 1 << only_branch.bits);
}

IkContinuation InverseKinematics::solve_continuous(const Transform& flange, const Joints& previous,
                                                   IkBranch branch) const {
    std::array<IkSolution, 8> raw;
    IkContinuation out;
    const int valid = solve_raw(flange, raw, 1 << branch.bits);
    if (!(valid & (1 << branch.bits)))
        return out;
    const IkSolution& solution = raw[branch.bits];
    const auto& limits = model_->limits();
    out.status = IkStatus::kOk;
    out.trig = solution.trig;
    for (int j = 0; j < kArmJoints; ++j) {
        const double angle = solution.joints[j];
        const double v = angle + kTwoPi * std::nearbyint((previous[j] - angle) * (1.0 / kTwoPi));
        if (v > limits[j].upper + kLimitSlack || v < limits[j].lower - kLimitSlack) {
            out.status = IkStatus::kOutsideLimits;
            out.joints[j] = v;
        } else {
            out.joints[j] = std::min(std::max(v, limits[j].lower), limits[j].upper);
            if (out.joints[j] != v) {
                // Moved onto the limit (within the slack): the solver's cosine is not this angle's.
                out.trig.cos[j] = std::cos(out.joints[j]);
                out.trig.sin[j] = std::sin(out.joints[j]);
            }
        }
    }
    return out;
}

IkBranch InverseKinematics::branch_of(const double* q) const {
    KinematicsData data(*model_);
    forward_kinematics(*model_, q, data);
    std::array<IkSolution, 8> raw;
    const int valid = solve_raw(data.flange, raw);
    IkBranch best_branch;
    double best = std::numeric_limits<double>::infinity();
    for (int bits = 0; bits < 8; ++bits) {
        if (!(valid & (1 << bits)))
            continue;
        double dist = 0;
        for (int j = 0; j < 6; ++j) {
            const double d = wrap_angle(raw[bits].joints[j] - q[j]);
            dist += d * d;
        }
        if (dist < best) {
            best = dist;
            best_branch.bits = static_cast<std::uint8_t>(bits);
        }
    }
    return best_branch;
}

std::vector<Joints> InverseKinematics::equivalents(const Joints& joints) const {
    std::vector<Joints> result{joints};
    const auto& limits = model_->limits();
    for (int j = 0; j < 6; ++j) {
        std::vector<Joints> expanded;
        for (const auto& q : result) {
            for (int k = -2; k <= 2; ++k) {
                const double v = q[j] + k * kTwoPi;
                if (v >= limits[j].lower - kLimitSlack && v <= limits[j].upper + kLimitSlack) {
                    auto copy = q;
                    copy[j] = std::min(std::max(v, limits[j].lower), limits[j].upper);
                    expanded.push_back(copy);
                }
            }
        }
        result.swap(expanded);
    }
    return result;
}

}  // namespace trajswarm
