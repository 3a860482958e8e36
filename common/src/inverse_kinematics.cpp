#include "trajswarm/inverse_kinematics.hpp"

#include <cmath>
#include <limits>

#include "trajswarm/error.hpp"
#include "trajswarm/kinematics.hpp"

namespace trajswarm {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// Slack on joint limits so that a configuration exactly at a limit survives the round trip.
constexpr double kLimitSlack = 1e-10;

double wrap_angle(double a) {
    return std::remainder(a, kTwoPi);
}

Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle) {
    return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

// Paden-Kahan subproblem 1: the angle of the rotation about unit `axis` taking p onto q
// (projected on the plane normal to the axis).
double rotation_angle_onto(const Eigen::Vector3d& axis, const Eigen::Vector3d& p,
                           const Eigen::Vector3d& q) {
    const Eigen::Vector3d u = p - axis * axis.dot(p);
    const Eigen::Vector3d v = q - axis * axis.dot(q);
    return std::atan2(axis.dot(u.cross(v)), u.dot(v));
}

// The in-limit 2*pi equivalent of angle nearest `reference`; false if none is in limits.
bool representative(double angle, const JointLimits& limits, double reference, double& out) {
    const double k_min = std::ceil((limits.lower - kLimitSlack - angle) / kTwoPi);
    const double k_max = std::floor((limits.upper + kLimitSlack - angle) / kTwoPi);
    if (k_min > k_max)
        return false;
    double k = std::round((reference - angle) / kTwoPi);
    k = std::min(std::max(k, k_min), k_max);
    out = std::min(std::max(angle + k * kTwoPi, limits.lower), limits.upper);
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
}

int InverseKinematics::solve_raw(const Transform& flange,
                                 std::array<IkSolution, 8>& raw_out) const {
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
    int valid = 0;
    for (int back = 0; back < 2; ++back) {
        const double rho = back ? -rho_abs : rho_abs;
        const double q1 = wrap_angle(azimuth - std::atan2(b, rho));
        const double px = rho - shoulder_x_, pz = h - shoulder_z_;
        const double dist_sq = px * px + pz * pz;
        double cos_gamma = (dist_sq - l2 * l2 - l3 * l3) / (2.0 * l2 * l3);
        if (std::abs(cos_gamma) > 1.0 + 1e-12)
            continue;
        cos_gamma = std::min(1.0, std::max(-1.0, cos_gamma));
        const double gamma_abs = std::acos(cos_gamma);
        const double phi = std::atan2(pz, px);
        for (int down = 0; down < 2; ++down) {
            // Elbow above the shoulder-wrist line: gamma < 0 in front, > 0 behind.
            const bool negative_gamma = (back == 0) == (down == 0);
            const double gamma = negative_gamma ? -gamma_abs : gamma_abs;
            const double alpha = phi - std::atan2(l3 * std::sin(gamma), l2 + l3 * std::cos(gamma));
            const double q2 = wrap_angle(elbow_angle0_ - alpha);
            const double q3 = wrap_angle(axis3_sign_ * (forearm_angle0_ - gamma));

            // Rotation of aligned frame 3.
            Eigen::Matrix3d r3 = Eigen::Matrix3d::Identity();
            const double q123[3] = {q1, q2, q3};
            for (int j = 0; j < 3; ++j) {
                r3 = r3 * model.aligned_origin(j).rotation *
                     rotation_about(Eigen::Vector3d::UnitZ(), q123[j]);
            }
            const Eigen::Matrix3d g = r3.transpose() * flange.rotation * wrist_rest_.transpose();

            // Subproblem 2: Rot(k4, q4) Rot(k5, q5) k6 = g k6.
            const Eigen::Vector3d p = k6_, q = g * k6_;
            const double c12 = k4_.dot(k5_);
            const double denom = c12 * c12 - 1.0;
            const double a = (c12 * k5_.dot(p) - k4_.dot(q)) / denom;
            const double bb = (c12 * k4_.dot(q) - k5_.dot(p)) / denom;
            const Eigen::Vector3d n = k4_.cross(k5_);
            const double g_sq =
                (p.squaredNorm() - a * a - bb * bb - 2.0 * a * bb * c12) / n.squaredNorm();
            if (g_sq < -1e-12)
                continue;
            const double g_abs = std::sqrt(std::max(0.0, g_sq));
            std::array<double, 3> wrist_angles[2];
            for (int sign = 0; sign < 2; ++sign) {
                const Eigen::Vector3d c = a * k4_ + bb * k5_ + (sign ? -g_abs : g_abs) * n;
                const double q5 = rotation_angle_onto(k5_, p, c);
                const double q4 = rotation_angle_onto(k4_, c, q);
                const Eigen::Matrix3d hm = rotation_about(k5_, -q5) * rotation_about(k4_, -q4) * g;
                Eigen::Vector3d v = k5_ - k6_ * k6_.dot(k5_);
                if (v.norm() < 1e-6)
                    v = k4_ - k6_ * k6_.dot(k4_);
                const double q6 = rotation_angle_onto(k6_, v, hm * v);
                wrist_angles[sign] = {wrap_angle(q4), wrap_angle(q5), wrap_angle(q6)};
            }
            // noflip is the solution with the larger q5 (q5 >= 0 for orthogonal wrists).
            const int noflip_index = wrist_angles[0][1] >= wrist_angles[1][1] ? 0 : 1;
            for (int flip = 0; flip < 2; ++flip) {
                const auto& wa = wrist_angles[flip ? 1 - noflip_index : noflip_index];
                const int bits = back | (down << 1) | (flip << 2);
                IkSolution& s = raw_out[bits];
                s.branch.bits = static_cast<std::uint8_t>(bits);
                s.joints = {q1, q2, q3, wa[0], wa[1], wa[2]};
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

bool InverseKinematics::solve_nearest(const Transform& flange, const double* reference,
                                      double* q_out, const IkBranch* only_branch,
                                      IkBranch* branch_out) const {
    std::array<IkSolution, 8> raw;
    const int valid = solve_raw(flange, raw);
    const auto& limits = model_->limits();
    double best = std::numeric_limits<double>::infinity();
    for (int bits = 0; bits < 8; ++bits) {
        if (!(valid & (1 << bits)))
            continue;
        if (only_branch && only_branch->bits != bits)
            continue;
        std::array<double, 6> q;
        double dist = 0;
        bool ok = true;
        for (int j = 0; j < 6 && ok; ++j) {
            ok = representative(raw[bits].joints[j], limits[j], reference[j], q[j]);
            dist += (q[j] - reference[j]) * (q[j] - reference[j]);
        }
        if (!ok || !(dist < best))
            continue;
        best = dist;
        for (int j = 0; j < 6; ++j)
            q_out[j] = q[j];
        if (branch_out)
            branch_out->bits = static_cast<std::uint8_t>(bits);
    }
    return best < std::numeric_limits<double>::infinity();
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

std::vector<std::array<double, 6>> InverseKinematics::equivalents(
    const std::array<double, 6>& joints) const {
    std::vector<std::array<double, 6>> result{joints};
    const auto& limits = model_->limits();
    for (int j = 0; j < 6; ++j) {
        std::vector<std::array<double, 6>> expanded;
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
