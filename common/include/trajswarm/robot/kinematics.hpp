#pragma once
// Forward kinematics, geometric Jacobian and manipulability. The model is read-only; all results go
// into a KinematicsData workspace sized once, so repeated calls allocate nothing.
#include <vector>

#include <Eigen/Core>

#include "trajswarm/robot/joints.hpp"
#include "trajswarm/robot/robot_model.hpp"
#include "trajswarm/spatial/pose.hpp"

namespace trajswarm {

struct KinematicsData {
    explicit KinematicsData(const RobotModel& model);

    // frames[i] (i = 1..dof) is the aligned frame of joint i after its rotation, in the base
    // frame; frames[0] is the base (identity). See RobotModel for the aligned convention.
    std::vector<Transform> frames;
    Transform flange;
    // Geometric Jacobian of the flange origin in the base frame: rows 0-2 linear, 3-5 angular.
    Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian;
};

// Computes data.frames and data.flange for joint vector q (model.dof() values).
void forward_kinematics(const RobotModel& model, const double* q, KinematicsData& data);
// The same frames without the flange (what the cost needs: sphere centres and det J).
void forward_kinematics_frames(const RobotModel& model, const double* q, KinematicsData& data);
// The same frames from the joints' cosines and sines (those the IK found: no sincos calls; the
// frames then differ from the ones from q in the last bits). Throws Error unless dof() is 6.
void forward_kinematics_frames(const RobotModel& model, const JointCosSin& trig,
                               KinematicsData& data);

// Computes data.jacobian from data.frames/flange (call forward_kinematics first).
void compute_jacobian(const RobotModel& model, KinematicsData& data);

// sqrt(det(J J^T)) (= |det J| for 6 joints; sqrt(det(J^T J)) for fewer than 6).
double manipulability(const KinematicsData& data);

// The closed form of |det J| for 6 joints whose axes 4, 5, 6 meet at one point, the wrist centre
// (what InverseKinematics requires). Taking the wrist centre w as the Jacobian's reference point
// (which leaves a square Jacobian's determinant unchanged), joints 4-6 move it not at all, so J is
// block triangular and det J = det[z_i x (w - p_i)]_{i=1..3} * det[z4 z5 z6]: a product of the
// arm's and the wrist's factors, with neither the Jacobian nor an LU. Equal to manipulability()
// up to rounding (tests/unit/test_kinematics.cpp). Call forward_kinematics first.
class SphericalWristManipulability {
  public:
    // Throws Error unless the chain has 6 joints with axes 4 and 5 meeting (at q = 0).
    explicit SphericalWristManipulability(const RobotModel& model);
    double operator()(const KinematicsData& data) const;
    // The wrist centre is frames[4].translation + offset * (axis 4).
    double wrist_offset_on_axis4() const { return wrist_offset_; }

  private:
    double wrist_offset_ = 0;
};

// The URDF frame of link i (0 = base, 1..dof moved links, dof + 1 = tip) after forward_kinematics.
Transform link_frame(const RobotModel& model, const KinematicsData& data, int link_index);

// World centre of collision sphere s of model.collision_spheres() after forward_kinematics.
Eigen::Vector3d collision_sphere_centre(const RobotModel& model, const KinematicsData& data,
                                        int sphere_index);

// Convenience: flange transform for q (allocates a workspace; not for hot loops).
Transform flange_transform(const RobotModel& model, const std::vector<double>& q);

}  // namespace trajswarm
