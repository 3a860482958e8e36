#include "trajswarm/robot/kinematics.hpp"

#include <cmath>
#include <string>

#include <Eigen/LU>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

KinematicsData::KinematicsData(const RobotModel& model)
    : frames(model.dof() + 1), jacobian(6, model.dof()) {
    jacobian.setZero();
}

namespace {

// The frames from each joint's cosine and sine (cos_sin(i, c, s)). Plain scalars rather than
// Eigen temporaries (whose mixed scalar and packet stores stalled store forwarding); every sum is
// formed in Eigen's order, so the frames are the same to the bit: (r t)_i = (r_i0 t_0 + r_i1 t_1)
// + r_i2 t_2.
template <typename CosSinOf>
void frames_from(const RobotModel& model, CosSinOf cos_sin, KinematicsData& data) {
    const int n = model.dof();
    double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // r[row][column]
    double p[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
        const Transform& origin = model.aligned_origin(i);
        const double* t = origin.translation.data();
        const Eigen::Matrix3d& o = origin.rotation;
        double next[3][3];
        for (int row = 0; row < 3; ++row) {
            p[row] = p[row] + (r[row][0] * t[0] + r[row][1] * t[1] + r[row][2] * t[2]);
            for (int col = 0; col < 3; ++col)
                next[row][col] =
                    r[row][0] * o(0, col) + r[row][1] * o(1, col) + r[row][2] * o(2, col);
        }
        // Post-multiplying by RotZ(q) mixes only the first two columns.
        double c, s;
        cos_sin(i, c, s);
        Transform& frame = data.frames[i + 1];
        for (int row = 0; row < 3; ++row) {
            const double x = next[row][0], y = next[row][1];
            r[row][0] = c * x + s * y;
            r[row][1] = c * y - s * x;
            r[row][2] = next[row][2];
            frame.rotation(row, 0) = r[row][0];
            frame.rotation(row, 1) = r[row][1];
            frame.rotation(row, 2) = r[row][2];
            frame.translation[row] = p[row];
        }
    }
}

}  // namespace

JointCosSin JointCosSin::of(const Joints& q) {
    JointCosSin out;
    for (int j = 0; j < kArmJoints; ++j) {
        out.cos[j] = std::cos(q[j]);
        out.sin[j] = std::sin(q[j]);
    }
    return out;
}

void forward_kinematics_frames(const RobotModel& model, const double* q, KinematicsData& data) {
    frames_from(
        model,
        [q](int i, double& c, double& s) {
            c = std::cos(q[i]);
            s = std::sin(q[i]);
        },
        data);
}

void forward_kinematics_frames(const RobotModel& model, const JointCosSin& trig,
                               KinematicsData& data) {
    if (model.dof() != kArmJoints) {
        throw Error("forward kinematics from cosines and sines: needs 6 joints, the chain has " +
                    std::to_string(model.dof()));
    }
    frames_from(
        model,
        [&trig](int i, double& c, double& s) {
            c = trig.cos[i];
            s = trig.sin[i];
        },
        data);
}

void forward_kinematics(const RobotModel& model, const double* q, KinematicsData& data) {
    forward_kinematics_frames(model, q, data);
    const Transform& last = data.frames[model.dof()];
    const Transform& tip = model.aligned_tip();
    data.flange.translation = last.translation + last.rotation * tip.translation;
    data.flange.rotation = last.rotation * tip.rotation;
}

void compute_jacobian(const RobotModel& model, KinematicsData& data) {
    const Eigen::Vector3d& end = data.flange.translation;
    for (int i = 0; i < model.dof(); ++i) {
        const Eigen::Vector3d z = data.frames[i + 1].rotation.col(2);
        data.jacobian.block<3, 1>(0, i) = z.cross(end - data.frames[i + 1].translation);
        data.jacobian.block<3, 1>(3, i) = z;
    }
}

double manipulability(const KinematicsData& data) {
    const auto& j = data.jacobian;
    if (j.cols() == 6) {
        const Eigen::Matrix<double, 6, 6> square = j;
        return std::abs(square.determinant());
    }
    if (j.cols() > 6) {
        const Eigen::Matrix<double, 6, 6> jjt = j * j.transpose();
        return std::sqrt(std::max(0.0, jjt.determinant()));
    }
    const Eigen::MatrixXd jtj = j.transpose() * j;
    return std::sqrt(std::max(0.0, jtj.determinant()));
}

SphericalWristManipulability::SphericalWristManipulability(const RobotModel& model) {
    if (model.dof() != 6) {
        throw Error("closed-form manipulability: needs 6 joints, the chain has " +
                    std::to_string(model.dof()));
    }
    KinematicsData data(model);
    const double zero[6] = {0, 0, 0, 0, 0, 0};
    forward_kinematics(model, zero, data);
    // Closest point of axis 5 on axis 4: p4 + s z4 with (p4 + s z4 - p5 - t z5) normal to both.
    const Eigen::Vector3d p4 = data.frames[4].translation, z4 = data.frames[4].rotation.col(2);
    const Eigen::Vector3d p5 = data.frames[5].translation, z5 = data.frames[5].rotation.col(2);
    const double b = z4.dot(z5);
    const double denom = 1.0 - b * b;
    if (denom < 1e-12)
        throw Error("closed-form manipulability: axes 4 and 5 are parallel; no spherical wrist");
    const Eigen::Vector3d w = p4 - p5;
    wrist_offset_ = (b * z5.dot(w) - z4.dot(w)) / denom;
}

double SphericalWristManipulability::operator()(const KinematicsData& data) const {
    const auto& f = data.frames;
    const Eigen::Vector3d z4 = f[4].rotation.col(2);
    const Eigen::Vector3d wrist = f[4].translation + wrist_offset_ * z4;
    const Eigen::Vector3d a1 = f[1].rotation.col(2).cross(wrist - f[1].translation);
    const Eigen::Vector3d a2 = f[2].rotation.col(2).cross(wrist - f[2].translation);
    const Eigen::Vector3d a3 = f[3].rotation.col(2).cross(wrist - f[3].translation);
    const double arm = a1.dot(a2.cross(a3));
    const double wrist_factor = z4.dot(f[5].rotation.col(2).cross(f[6].rotation.col(2)));
    return std::abs(arm * wrist_factor);
}

Transform link_frame(const RobotModel& model, const KinematicsData& data, int link_index) {
    if (link_index == 0)
        return Transform::identity();
    if (link_index == model.dof() + 1)
        return data.flange;
    Transform frame = data.frames[link_index];
    frame.rotation = frame.rotation * model.axis_alignment(link_index - 1).transpose();
    return frame;
}

Eigen::Vector3d collision_sphere_centre(const RobotModel& model, const KinematicsData& data,
                                        int sphere_index) {
    const CollisionSphere& sphere = model.collision_spheres()[sphere_index];
    return data.frames[sphere.link_index] * model.aligned_sphere_centres()[sphere_index];
}

Transform flange_transform(const RobotModel& model, const std::vector<double>& q) {
    KinematicsData data(model);
    forward_kinematics(model, q.data(), data);
    return data.flange;
}

}  // namespace trajswarm
