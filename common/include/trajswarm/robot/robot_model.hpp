#pragma once
// The immutable description of a serial revolute arm, loaded from URDF. One RobotModel serves many
// threads; everything that changes per evaluation lives in KinematicsData (kinematics.hpp).
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/spatial/pose.hpp"

namespace trajswarm {

struct JointLimits {
    double lower = 0;         // rad
    double upper = 0;         // rad
    double velocity = 0;      // rad/s, > 0
    double acceleration = 0;  // rad/s^2, > 0; not in URDF: see set_acceleration_limits
    // N m, > 0; 0 = unknown. URDF's <limit effort> when positive, else set_torque_limits.
    double torque = 0;
};

// Mass properties of one moved link (with the fixed links merged into it), in the aligned frame
// of its joint (see RobotModel): centre of mass, and inertia about the centre of mass.
struct LinkInertia {
    double mass = 0;  // kg, >= 0
    Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m^2, symmetric
};

// A collision sphere fixed to a link. link_index 0 is the base link, i (1..dof) the link moved by
// joint i, dof + 1 the tip link. centre is expressed in that link's URDF frame.
struct CollisionSphere {
    int link_index = 0;
    std::string link_name;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0;
};

class RobotModel {
  public:
    // Loads the serial chain from base_link to tip_link. Throws Error naming the problem for
    // malformed XML, missing links, a branching or non-revolute chain, missing limits, NaN values,
    // a negative mass or an inertia that is not symmetric positive definite.
    static RobotModel from_urdf_string(const std::string& urdf_xml,
                                       const std::string& base_link = "base_link",
                                       const std::string& tip_link = "tool0");
    static RobotModel from_urdf_file(const std::string& path,
                                     const std::string& base_link = "base_link",
                                     const std::string& tip_link = "tool0");

    // Reads `acceleration_limits: [a1, ..., an]` (rad/s^2) from a YAML file and applies them, and
    // `torque_limits: [t1, ..., tn]` (N m) when the file has them.
    void load_acceleration_limits(const std::string& yaml_path);
    void set_acceleration_limits(const std::vector<double>& accelerations);
    // Per-joint torque limits (N m, positive, finite), e.g. `torque_limits:` of the limits file.
    void set_torque_limits(const std::vector<double>& torques);
    // True when every joint has a torque limit.
    bool has_torque_limits() const;

    int dof() const { return static_cast<int>(joint_names_.size()); }
    const std::string& name() const { return name_; }
    const std::string& base_link() const { return base_link_; }
    const std::string& tip_link() const { return tip_link_; }
    const std::vector<std::string>& joint_names() const { return joint_names_; }
    // link_names()[0] is the base, [i] the link moved by joint i, [dof + 1] the tip.
    const std::vector<std::string>& link_names() const { return link_names_; }
    const std::vector<JointLimits>& limits() const { return limits_; }
    const std::vector<CollisionSphere>& collision_spheres() const { return collision_spheres_; }
    // Collision elements that are not spheres (meshes, boxes...) are not used by the cost.
    int ignored_collision_elements() const { return ignored_collision_elements_; }

    // Kinematic structure in "aligned" joint frames whose z axis is the joint axis:
    // frame_i = frame_{i-1} * aligned_origin(i) * RotZ(q_i), frame_0 = identity (base link),
    // flange = frame_dof * aligned_tip(). The URDF link frame i is frame_i * axis_alignment(i)^T.
    const Transform& aligned_origin(int joint) const { return aligned_origins_[joint]; }
    const Eigen::Matrix3d& axis_alignment(int joint) const { return axis_alignments_[joint]; }
    const Transform& aligned_tip() const { return aligned_tip_; }
    // Sphere centres expressed in the aligned frame of their link (precomputed for the hot loop).
    const std::vector<Eigen::Vector3d>& aligned_sphere_centres() const {
        return aligned_sphere_centres_;
    }

    // link_inertias()[i] belongs to the link moved by joint i + 1 (base inertia never matters for
    // a fixed base). URDF links without <inertial> count as massless.
    const std::vector<LinkInertia>& link_inertias() const { return link_inertias_; }
    // Sum of the moved links' masses (kg); the base's mass is base_mass().
    double moving_mass() const;
    double base_mass() const { return base_mass_; }

    bool within_limits(const double* q, double tolerance = 0.0) const;

    // Mounts a tool on the flange: afterwards the model's tip frame (KinematicsData::flange, the
    // Jacobian's reference point, what the IK solves for) is the tool centre point,
    // flange * tcp_from_flange, and the tool's spheres (centres in the flange frame) are collision
    // spheres of the last link named `tool_name`. Call before building an InverseKinematics.
    // Throws Error on a non-finite or non-rotation transform, or a sphere that is not finite with
    // a positive radius.
    void attach_tool(const Transform& tcp_from_flange,
                     const std::vector<std::pair<Eigen::Vector3d, double>>& spheres_in_flange,
                     const std::string& tool_name = "tool");

  private:
    std::string name_, base_link_, tip_link_;
    std::vector<std::string> joint_names_, link_names_;
    std::vector<JointLimits> limits_;
    std::vector<CollisionSphere> collision_spheres_;
    std::vector<Eigen::Vector3d> aligned_sphere_centres_;
    int ignored_collision_elements_ = 0;
    std::vector<Transform> aligned_origins_;
    std::vector<Eigen::Matrix3d> axis_alignments_;
    Transform aligned_tip_;
    std::vector<LinkInertia> link_inertias_;
    double base_mass_ = 0;
};

}  // namespace trajswarm
