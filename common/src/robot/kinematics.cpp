#include "trajswarm/robot/kinematics.hpp"

#include <cmath>

#include <Eigen/LU>

namespace trajswarm {

KinematicsData::KinematicsData(const RobotModel& model)
    : frames(model.dof() + 1), jacobian(6, model.dof()) {
    jacobian.setZero();
}

void forward_kinematics(const RobotModel& model, const double* q, KinematicsData& data) {
    const int n = model.dof();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
        const Transform& origin = model.aligned_origin(i);
        p += r * origin.translation;
        r = r * origin.rotation;
        // Post-multiplying by RotZ(q) mixes only the first two columns.
        const double c = std::cos(q[i]);
        const double s = std::sin(q[i]);
        const Eigen::Vector3d x = r.col(0);
        const Eigen::Vector3d y = r.col(1);
        r.col(0) = c * x + s * y;
        r.col(1) = c * y - s * x;
        data.frames[i + 1].rotation = r;
        data.frames[i + 1].translation = p;
    }
    const Transform& tip = model.aligned_tip();
    data.flange.translation = p + r * tip.translation;
    data.flange.rotation = r * tip.rotation;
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
