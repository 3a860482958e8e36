// RNEA after Luh, Walker and Paul (1980) in the form of Craig's "Introduction to Robotics", CRBA
// after Featherstone's "Rigid Body Dynamics Algorithms" (2008), both in the aligned joint frames
// of RobotModel (z = joint axis). Notation: docs/dynamics.md.
#include "trajswarm/robot/dynamics.hpp"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d s;
    s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return s;
}

// Inertia about a new point for a body whose centre of mass is at offset c from it.
Eigen::Matrix3d parallel_axis(double mass, const Eigen::Vector3d& c) {
    return mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

// link (in aligned frame dof) + payload (in the flange frame) as one body.
LinkInertia merge_payload(const LinkInertia& link, const Payload& payload,
                          const Transform& flange) {
    if (payload.mass == 0)
        return link;
    const Eigen::Vector3d payload_com = flange * payload.centre_of_mass;
    const Eigen::Matrix3d payload_inertia =
        flange.rotation * payload.inertia * flange.rotation.transpose();
    LinkInertia merged;
    merged.mass = link.mass + payload.mass;
    merged.centre_of_mass =
        (link.mass * link.centre_of_mass + payload.mass * payload_com) / merged.mass;
    merged.inertia =
        link.inertia + parallel_axis(link.mass, link.centre_of_mass - merged.centre_of_mass) +
        payload_inertia + parallel_axis(payload.mass, payload_com - merged.centre_of_mass);
    return merged;
}

// Spatial inertia about the frame origin, angular rows first (Featherstone's convention).
Eigen::Matrix<double, 6, 6> spatial_inertia(const LinkInertia& link) {
    Eigen::Matrix<double, 6, 6> s;
    const Eigen::Matrix3d h = skew(link.mass * link.centre_of_mass);
    s.topLeftCorner<3, 3>() = link.inertia + parallel_axis(link.mass, link.centre_of_mass);
    s.topRightCorner<3, 3>() = h;
    s.bottomLeftCorner<3, 3>() = h.transpose();
    s.bottomRightCorner<3, 3>() = link.mass * Eigen::Matrix3d::Identity();
    return s;
}

// Frame i's orientation in frame i - 1: origin rotation times RotZ(q).
void joint_rotation(const Transform& origin, double q, Eigen::Matrix3d& r) {
    const double c = std::cos(q);
    const double s = std::sin(q);
    r.col(0) = c * origin.rotation.col(0) + s * origin.rotation.col(1);
    r.col(1) = c * origin.rotation.col(1) - s * origin.rotation.col(0);
    r.col(2) = origin.rotation.col(2);
}

}  // namespace

void validate_payload(const Payload& p) {
    if (!std::isfinite(p.mass) || p.mass < 0)
        throw Error("payload: mass must be finite and >= 0 kg (got " + std::to_string(p.mass) +
                    ")");
    if (!p.centre_of_mass.allFinite())
        throw Error("payload: the centre of mass must be finite");
    if (!p.inertia.allFinite())
        throw Error("payload: the inertia must be finite");
    if ((p.inertia - p.inertia.transpose()).cwiseAbs().maxCoeff() >
        1e-12 * std::max(1.0, p.inertia.cwiseAbs().maxCoeff())) {
        throw Error("payload: the inertia matrix must be symmetric");
    }
    const Eigen::Vector3d eig =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(p.inertia).eigenvalues();
    if (eig.minCoeff() < -1e-12 * std::max(1.0, eig.maxCoeff())) {
        throw Error("payload: the inertia is not positive semi-definite (smallest eigenvalue " +
                    std::to_string(eig.minCoeff()) + " kg m^2)");
    }
    if (p.mass == 0 && eig.maxCoeff() > 0)
        throw Error("payload: an inertia without mass");
}

DynamicsModel::DynamicsModel(const RobotModel& robot, const Payload& payload,
                             double link_inertia_scale)
    : payload_(payload) {
    validate_payload(payload);
    if (!std::isfinite(link_inertia_scale) || !(link_inertia_scale > 0))
        throw Error("dynamics: the link inertia scale must be positive and finite");
    const int n = robot.dof();
    for (int i = 0; i < n; ++i) {
        LinkInertia link = robot.link_inertias()[i];
        link.mass *= link_inertia_scale;
        link.inertia *= link_inertia_scale;
        links_.push_back(link);
        origins_.push_back(robot.aligned_origin(i));
        torque_limits_.push_back(robot.limits()[i].torque);
    }
    flange_ = robot.aligned_tip();
    links_.back() = merge_payload(links_.back(), payload, flange_);
}

bool DynamicsModel::has_torque_limits() const {
    for (double t : torque_limits_) {
        if (!(t > 0))
            return false;
    }
    return true;
}

DynamicsData::DynamicsData(const DynamicsModel& model)
    : tau(model.dof()),
      mass_matrix(model.dof(), model.dof()),
      nonlinear(model.dof()),
      gravity_torque(model.dof()),
      qdd(model.dof()),
      rotation(model.dof()),
      omega(model.dof()),
      omega_dot(model.dof()),
      accel(model.dof()),
      force(model.dof()),
      moment(model.dof()),
      composite(model.dof()),
      zero(Eigen::VectorXd::Zero(model.dof())),
      rhs(model.dof()),
      cholesky(model.dof()) {
    tau.setZero();
    mass_matrix.setZero();
    nonlinear.setZero();
    gravity_torque.setZero();
    qdd.setZero();
}

void inverse_dynamics(const DynamicsModel& model, const double* q, const double* qd,
                      const double* qdd, DynamicsData& data) {
    const int n = model.dof();
    // Outward: velocities and accelerations; the base accelerates against gravity.
    Eigen::Vector3d w_prev = Eigen::Vector3d::Zero();
    Eigen::Vector3d wd_prev = Eigen::Vector3d::Zero();
    Eigen::Vector3d a_prev = -model.gravity;
    for (int i = 0; i < n; ++i) {
        joint_rotation(model.origin(i), q[i], data.rotation[i]);
        const Eigen::Matrix3d rt = data.rotation[i].transpose();
        const Eigen::Vector3d& p = model.origin(i).translation;
        const Eigen::Vector3d w_in = rt * w_prev;
        Eigen::Vector3d& w = data.omega[i];
        Eigen::Vector3d& wd = data.omega_dot[i];
        w = w_in;
        w.z() += qd[i];
        wd = rt * wd_prev + w_in.cross(Eigen::Vector3d(0, 0, qd[i]));
        wd.z() += qdd[i];
        data.accel[i] = rt * (a_prev + wd_prev.cross(p) + w_prev.cross(w_prev.cross(p)));
        const LinkInertia& link = model.link(i);
        const Eigen::Vector3d& c = link.centre_of_mass;
        const Eigen::Vector3d ac = data.accel[i] + wd.cross(c) + w.cross(w.cross(c));
        data.force[i] = link.mass * ac;
        data.moment[i] = link.inertia * wd + w.cross(link.inertia * w);
        w_prev = w;
        wd_prev = wd;
        a_prev = data.accel[i];
    }
    // Inward: forces and moments each link exerts on the next, about its own origin.
    for (int i = n - 1; i >= 0; --i) {
        const Eigen::Vector3d& c = model.link(i).centre_of_mass;
        Eigen::Vector3d m = data.moment[i] + c.cross(data.force[i]);
        if (i + 1 < n) {
            const Eigen::Vector3d f_child = data.rotation[i + 1] * data.force[i + 1];
            m += data.rotation[i + 1] * data.moment[i + 1] +
                 model.origin(i + 1).translation.cross(f_child);
            data.force[i] += f_child;
        }
        data.moment[i] = m;
        data.tau(i) = m.z();
    }
}

void compute_mass_matrix(const DynamicsModel& model, const double* q, DynamicsData& data) {
    const int n = model.dof();
    for (int i = 0; i < n; ++i) {
        joint_rotation(model.origin(i), q[i], data.rotation[i]);
        data.composite[i] = spatial_inertia(model.link(i));
    }
    // Composite inertias, tip to base: I_parent += X^T I_child X, X the motion transform from
    // the parent's coordinates to the child's.
    for (int i = n - 1; i > 0; --i) {
        const Eigen::Matrix3d e = data.rotation[i].transpose();
        Eigen::Matrix<double, 6, 6> x = Eigen::Matrix<double, 6, 6>::Zero();
        x.topLeftCorner<3, 3>() = e;
        x.bottomRightCorner<3, 3>() = e;
        x.bottomLeftCorner<3, 3>() = -e * skew(model.origin(i).translation);
        data.composite[i - 1].noalias() += x.transpose() * data.composite[i] * x;
    }
    // Column i: the force that accelerating joint i alone needs, carried to every joint below.
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3d moment = data.composite[i].block<3, 1>(0, 2);
        Eigen::Vector3d force = data.composite[i].block<3, 1>(3, 2);
        data.mass_matrix(i, i) = moment.z();
        for (int j = i; j > 0; --j) {
            const Eigen::Vector3d f = data.rotation[j] * force;
            moment = data.rotation[j] * moment + model.origin(j).translation.cross(f);
            force = f;
            data.mass_matrix(i, j - 1) = moment.z();
            data.mass_matrix(j - 1, i) = moment.z();
        }
    }
}

void compute_nonlinear_effects(const DynamicsModel& model, const double* q, const double* qd,
                               DynamicsData& data) {
    inverse_dynamics(model, q, qd, data.zero.data(), data);
    data.nonlinear = data.tau;
}

void compute_gravity(const DynamicsModel& model, const double* q, DynamicsData& data) {
    inverse_dynamics(model, q, data.zero.data(), data.zero.data(), data);
    data.gravity_torque = data.tau;
}

void forward_dynamics(const DynamicsModel& model, const double* q, const double* qd,
                      const double* tau, DynamicsData& data) {
    compute_mass_matrix(model, q, data);
    compute_nonlinear_effects(model, q, qd, data);
    for (int i = 0; i < model.dof(); ++i)
        data.rhs(i) = tau[i] - data.nonlinear(i);
    data.cholesky.compute(data.mass_matrix);
    data.qdd = data.rhs;
    data.cholesky.solveInPlace(data.qdd);
}

double kinetic_energy(const DynamicsModel& model, const double* q, const double* qd,
                      DynamicsData& data) {
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();  // of the frame origin, in the frame
    double energy = 0;
    for (int i = 0; i < model.dof(); ++i) {
        joint_rotation(model.origin(i), q[i], data.rotation[i]);
        const Eigen::Matrix3d rt = data.rotation[i].transpose();
        v = rt * (v + w.cross(model.origin(i).translation));
        w = rt * w;
        w.z() += qd[i];
        const LinkInertia& link = model.link(i);
        const Eigen::Vector3d vc = v + w.cross(link.centre_of_mass);
        energy += 0.5 * link.mass * vc.squaredNorm() + 0.5 * w.dot(link.inertia * w);
    }
    return energy;
}

double potential_energy(const DynamicsModel& model, const double* q, DynamicsData& data) {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double energy = 0;
    for (int i = 0; i < model.dof(); ++i) {
        joint_rotation(model.origin(i), q[i], data.rotation[i]);
        p += r * model.origin(i).translation;
        r = r * data.rotation[i];
        const LinkInertia& link = model.link(i);
        energy -= link.mass * model.gravity.dot(p + r * link.centre_of_mass);
    }
    return energy;
}

}  // namespace trajswarm
