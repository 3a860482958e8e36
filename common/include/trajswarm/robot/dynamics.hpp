#pragma once
// Rigid-body dynamics of the serial arm: recursive Newton-Euler inverse dynamics (RNEA), the joint
// space mass matrix by the composite-rigid-body algorithm (CRBA), the Coriolis/centrifugal and
// gravity terms, forward dynamics (M qdd = tau - C qd - g), and the energies used to check them.
// Same split as the kinematics: DynamicsModel is immutable (the robot's mass properties plus a
// payload, passed by value), DynamicsData is the per-thread workspace sized once, so repeated
// calls allocate nothing. Equations and conventions: docs/dynamics.md.
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "trajswarm/spatial/pose.hpp"
#include "trajswarm/robot/robot_model.hpp"

namespace trajswarm {

// A rigid payload fixed to the flange. centre_of_mass is in the flange frame (m); inertia is about
// the centre of mass with the flange frame's axes (kg m^2), symmetric positive semi-definite.
struct Payload {
    double mass = 0;  // kg
    Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

// Throws Error naming the problem: negative or non-finite mass, non-finite centre of mass,
// an asymmetric or indefinite inertia, or an inertia without mass.
void validate_payload(const Payload& payload);

class DynamicsModel {
  public:
    // The robot's link inertias, every link's mass and inertia multiplied by link_inertia_scale
    // (> 0; a model error for simulations, 1 = as in the URDF), plus the payload on the last link.
    // Gravity: (0, 0, -9.81) m/s^2 in the base frame. Throws Error on a bad payload or scale.
    explicit DynamicsModel(const RobotModel& robot, const Payload& payload = {},
                           double link_inertia_scale = 1.0);

    int dof() const { return static_cast<int>(links_.size()); }
    // Link i's mass properties in the aligned frame of joint i + 1, payload included for the last.
    const LinkInertia& link(int i) const { return links_[i]; }
    const Transform& origin(int i) const { return origins_[i]; }
    const Transform& flange() const { return flange_; }  // aligned frame dof -> flange frame
    const Payload& payload() const { return payload_; }
    // N m per joint; 0 where the robot has none.
    const std::vector<double>& torque_limits() const { return torque_limits_; }
    bool has_torque_limits() const;

    Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);

  private:
    std::vector<LinkInertia> links_;
    std::vector<Transform> origins_;
    Transform flange_;
    Payload payload_;
    std::vector<double> torque_limits_;
};

struct DynamicsData {
    explicit DynamicsData(const DynamicsModel& model);

    Eigen::VectorXd tau;             // inverse_dynamics
    Eigen::MatrixXd mass_matrix;     // compute_mass_matrix (symmetric, both triangles)
    Eigen::VectorXd nonlinear;       // compute_nonlinear_effects: C(q, qd) qd + g(q)
    Eigen::VectorXd gravity_torque;  // compute_gravity: g(q)
    Eigen::VectorXd qdd;             // forward_dynamics

    // Workspace of the recursions, per link in its own aligned frame.
    std::vector<Eigen::Matrix3d> rotation;  // frame i in frame i - 1
    std::vector<Eigen::Vector3d> omega, omega_dot, accel, force, moment;
    std::vector<Eigen::Matrix<double, 6, 6>> composite;
    Eigen::VectorXd zero, rhs;
    Eigen::LLT<Eigen::MatrixXd> cholesky;
};

// tau = M(q) qdd + C(q, qd) qd + g(q) into data.tau (RNEA). Arrays of model.dof() values.
void inverse_dynamics(const DynamicsModel& model, const double* q, const double* qd,
                      const double* qdd, DynamicsData& data);
// M(q) into data.mass_matrix (CRBA).
void compute_mass_matrix(const DynamicsModel& model, const double* q, DynamicsData& data);
// C(q, qd) qd + g(q) into data.nonlinear (RNEA with qdd = 0).
void compute_nonlinear_effects(const DynamicsModel& model, const double* q, const double* qd,
                               DynamicsData& data);
// g(q) into data.gravity_torque (RNEA with qd = qdd = 0).
void compute_gravity(const DynamicsModel& model, const double* q, DynamicsData& data);
// qdd = M(q)^-1 (tau - C(q, qd) qd - g(q)) into data.qdd; also fills mass_matrix and nonlinear.
void forward_dynamics(const DynamicsModel& model, const double* q, const double* qd,
                      const double* tau, DynamicsData& data);

// sum over links of 1/2 m v_c^2 + 1/2 w^T I_c w, from the links' velocities (not from M).
double kinetic_energy(const DynamicsModel& model, const double* q, const double* qd,
                      DynamicsData& data);
// -sum over links of m gravity . p_c (zero at the base origin).
double potential_energy(const DynamicsModel& model, const double* q, DynamicsData& data);

}  // namespace trajswarm
