#pragma once
// Rigid transforms as a rotation matrix plus a translation: cheaper to compose than a 4x4 matrix
// and exact enough for the 1e-12 comparisons the tests make.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace trajswarm {

struct Transform {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();

    static Transform identity() { return Transform{}; }

    Transform operator*(const Transform& other) const {
        return Transform{rotation * other.rotation, rotation * other.translation + translation};
    }
    Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
        return rotation * point + translation;
    }
    Transform inverse() const {
        Eigen::Matrix3d rt = rotation.transpose();
        return Transform{rt, -(rt * translation)};
    }
};

// A tool pose as users write it: position in metres, orientation as a unit quaternion.
struct Pose {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

    Transform to_transform() const {
        return Transform{orientation.normalized().toRotationMatrix(), position};
    }
    static Pose from_transform(const Transform& t) {
        Pose pose;
        pose.position = t.translation;
        pose.orientation = Eigen::Quaterniond(t.rotation).normalized();
        // Canonical sign: w >= 0, so equal rotations print equal quaternions.
        if (pose.orientation.w() < 0) pose.orientation.coeffs() *= -1.0;
        return pose;
    }
};

// Angle of the rotation taking a to b, in radians, in [0, pi]; robust near 0.
inline double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    Eigen::Matrix3d r = a.transpose() * b;
    Eigen::Vector3d axis_sin(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
    double s = 0.5 * axis_sin.norm();
    double c = 0.5 * (r.trace() - 1.0);
    return std::atan2(s, c);
}

}  // namespace trajswarm
