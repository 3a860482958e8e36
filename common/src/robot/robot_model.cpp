// URDF loading with urdfdom, plus the checks urdfdom does not make (chain shape, limits, NaN).
#include "trajswarm/robot/robot_model.hpp"

#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Eigenvalues>

#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

// urdfdom reports why it failed only through console_bridge; collect those messages so that the
// exception can carry them. console_bridge's handler is process-global, hence the mutex.
class CollectingOutputHandler : public console_bridge::OutputHandler {
  public:
    void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
        if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
            messages += (messages.empty() ? "" : "; ") + text;
        if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
            errors += (errors.empty() ? "" : "; ") + text;
    }
    std::string messages;
    // urdfdom logs some errors yet returns a model without the element (e.g. an <inertial> whose
    // mass is "nan" is dropped): those must not pass silently.
    std::string errors;
};

std::mutex& console_bridge_mutex() {
    static std::mutex mutex;
    return mutex;
}

urdf::ModelInterfaceSharedPtr parse_with_messages(const std::string& xml, std::string& messages,
                                                  std::string& errors) {
    std::lock_guard<std::mutex> lock(console_bridge_mutex());
    CollectingOutputHandler handler;
    console_bridge::useOutputHandler(&handler);
    urdf::ModelInterfaceSharedPtr model;
    try {
        model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
        handler.messages += std::string("; ") + e.what();
    }
    console_bridge::restorePreviousOutputHandler();
    messages = handler.messages;
    errors = handler.errors;
    return model;
}

bool finite(const urdf::Vector3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

Transform to_transform(const urdf::Pose& pose, const std::string& what) {
    const urdf::Rotation& r = pose.rotation;
    if (!finite(pose.position) || !std::isfinite(r.x) || !std::isfinite(r.y) ||
        !std::isfinite(r.z) || !std::isfinite(r.w)) {
        throw Error("URDF: " + what + " has a non-finite origin (NaN or inf in xyz or rpy)");
    }
    Transform t;
    t.translation = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
    t.rotation = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
    return t;
}

// A rotation whose z column is `axis` (unit), chosen deterministically.
Eigen::Matrix3d alignment_for_axis(const Eigen::Vector3d& axis) {
    if ((axis - Eigen::Vector3d::UnitZ()).norm() < 1e-15)
        return Eigen::Matrix3d::Identity();
    Eigen::Vector3d helper =
        std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    Eigen::Vector3d x = (helper - axis * axis.dot(helper)).normalized();
    Eigen::Vector3d y = axis.cross(x);
    Eigen::Matrix3d a;
    a.col(0) = x;
    a.col(1) = y;
    a.col(2) = axis;
    return a;
}

// Mass, first moment and inertia about the aligned joint frame's origin: what adds up when fixed
// links (and their inertials) merge into one moved link.
struct MassAccumulator {
    double mass = 0;
    Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia_about_origin = Eigen::Matrix3d::Zero();

    void add(double m, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia_about_com) {
        mass += m;
        first_moment += m * com;
        inertia_about_origin +=
            inertia_about_com +
            m * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
    }
    LinkInertia about_centre_of_mass() const {
        LinkInertia link;
        link.mass = mass;
        if (mass > 0) {
            const Eigen::Vector3d c = first_moment / mass;
            link.centre_of_mass = c;
            link.inertia =
                inertia_about_origin -
                mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
        } else {
            link.inertia = inertia_about_origin;
        }
        return link;
    }
};

// The inertial of a URDF link, checked, with its inertia expressed in the link frame.
void read_inertial(const urdf::Link& link, double& mass, Eigen::Vector3d& com,
                   Eigen::Matrix3d& inertia) {
    const urdf::Inertial& in = *link.inertial;
    const std::string what = "<inertial> of link '" + link.name + "'";
    if (!std::isfinite(in.mass))
        throw Error("URDF: " + what + " has a non-finite mass");
    if (in.mass < 0) {
        throw Error("URDF: " + what + " has a negative mass (" + std::to_string(in.mass) +
                    " kg); a mass must be >= 0");
    }
    const double values[] = {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
    for (double v : values) {
        if (!std::isfinite(v))
            throw Error("URDF: " + what + " has a non-finite inertia (NaN or inf in ixx..izz)");
    }
    const Transform origin = to_transform(in.origin, what);
    Eigen::Matrix3d local;
    local << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const bool all_zero = local.cwiseAbs().maxCoeff() == 0.0;
    if (!(in.mass == 0 && all_zero)) {
        const Eigen::Vector3d eig =
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(local).eigenvalues();
        if (!(eig.minCoeff() > 1e-12 * std::max(1.0, eig.maxCoeff()))) {
            throw Error("URDF: " + what +
                        " has an inertia that is not positive definite (eigenvalues " +
                        std::to_string(eig(0)) + ", " + std::to_string(eig(1)) + ", " +
                        std::to_string(eig(2)) + " kg m^2); a body with mass needs ixx, iyy, izz " +
                        "> 0 and a positive definite matrix");
        }
        if (!(in.mass > 0)) {
            throw Error("URDF: " + what + " has an inertia but zero mass");
        }
    }
    mass = in.mass;
    com = origin.translation;
    inertia = origin.rotation * local * origin.rotation.transpose();
}

}  // namespace

RobotModel RobotModel::from_urdf_file(const std::string& path, const std::string& base_link,
                                      const std::string& tip_link) {
    std::ifstream in(path);
    if (!in)
        throw Error("URDF: cannot open file '" + path + "'");
    std::stringstream buffer;
    buffer << in.rdbuf();
    try {
        return from_urdf_string(buffer.str(), base_link, tip_link);
    } catch (const Error& e) {
        throw Error(std::string(e.what()) + " (file '" + path + "')");
    }
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& base_link,
                                        const std::string& tip_link) {
    if (xml.find_first_not_of(" \t\r\n") == std::string::npos)
        throw Error("URDF: the document is empty");
    std::string messages;
    std::string errors;
    urdf::ModelInterfaceSharedPtr urdf_model = parse_with_messages(xml, messages, errors);
    if (!urdf_model) {
        throw Error("URDF: malformed document" +
                    (messages.empty() ? std::string() : ": " + messages));
    }
    if (!errors.empty())
        throw Error("URDF: malformed element: " + errors);
    auto base = urdf_model->getLink(base_link);
    if (!base)
        throw Error("URDF: base link '" + base_link + "' not found");
    auto tip = urdf_model->getLink(tip_link);
    if (!tip)
        throw Error("URDF: tip link '" + tip_link + "' not found");

    // Walk from the tip up to the base, then reverse.
    std::vector<urdf::JointConstSharedPtr> joints_reversed;
    std::vector<urdf::LinkConstSharedPtr> links_reversed;
    urdf::LinkConstSharedPtr link = tip;
    while (link->name != base_link) {
        links_reversed.push_back(link);
        auto parent_joint = link->parent_joint;
        if (!parent_joint || !link->getParent()) {
            throw Error("URDF: tip link '" + tip_link + "' is not below base link '" + base_link +
                        "' (reached root '" + link->name + "')");
        }
        joints_reversed.push_back(parent_joint);
        link = link->getParent();
        // urdfdom accepts a joint whose parent is its own child (or an ancestor): without this
        // bound the walk never ends (found by tests/fuzz, fuzz_urdf).
        if (links_reversed.size() > urdf_model->links_.size()) {
            throw Error("URDF: the links above tip link '" + tip_link +
                        "' form a cycle (through link '" + link->name + "')");
        }
    }
    links_reversed.push_back(base);

    RobotModel model;
    model.name_ = urdf_model->getName();
    model.base_link_ = base_link;
    model.tip_link_ = tip_link;
    model.link_names_.push_back(base_link);

    // Joint frames: pending accumulates the fixed transforms since the last revolute joint.
    Transform pending = Transform::identity();
    Eigen::Matrix3d previous_alignment = Eigen::Matrix3d::Identity();
    // Which model link each URDF link of the chain belongs to (fixed joints merge links).
    std::vector<std::pair<urdf::LinkConstSharedPtr, int>> chain_links;
    std::vector<Transform> link_offsets;  // URDF link frame relative to its model link frame
    chain_links.push_back({base, 0});
    link_offsets.push_back(Transform::identity());
    Transform offset_since_joint = Transform::identity();

    for (int k = static_cast<int>(joints_reversed.size()) - 1; k >= 0; --k) {
        const auto& joint = joints_reversed[k];
        const auto& child = links_reversed[k];
        const std::string what = "joint '" + joint->name + "'";
        urdf::LinkConstSharedPtr parent = links_reversed[k + 1];
        // A branching chain: another movable joint hanging off a link of the chain (fixed children
        // such as sensor frames are harmless; so is anything attached to the base itself).
        if (parent->name != base_link) {
            for (const auto& sibling : parent->child_joints) {
                if (sibling->name != joint->name && sibling->type != urdf::Joint::FIXED) {
                    throw Error("URDF: the chain branches at link '" + parent->name + "': joint '" +
                                sibling->name + "' is a second movable joint besides '" +
                                joint->name + "'; only serial chains are supported");
                }
            }
        }
        Transform origin = to_transform(joint->parent_to_joint_origin_transform, what);
        if (joint->type == urdf::Joint::FIXED) {
            pending = pending * origin;
            offset_since_joint = offset_since_joint * origin;
            chain_links.push_back({child, model.dof()});
            link_offsets.push_back(offset_since_joint);
            continue;
        }
        if (joint->type != urdf::Joint::REVOLUTE) {
            static const char* names[] = {"unknown",  "revolute", "continuous", "prismatic",
                                          "floating", "planar",   "fixed"};
            int t = static_cast<int>(joint->type);
            throw Error("URDF: " + what + " is " + std::string(t >= 0 && t <= 6 ? names[t] : "?") +
                        "; only revolute joints (with limits) are supported");
        }
        if (!finite(joint->axis))
            throw Error("URDF: " + what + " has a non-finite axis");
        Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
        if (axis.norm() < 1e-12)
            throw Error("URDF: " + what + " has a zero axis");
        axis.normalize();
        if (!joint->limits)
            throw Error("URDF: " + what + " has no <limit> element");
        const auto& lim = *joint->limits;
        if (!std::isfinite(lim.lower) || !std::isfinite(lim.upper) ||
            !std::isfinite(lim.velocity)) {
            throw Error("URDF: " + what + " has a non-finite limit (lower, upper or velocity)");
        }
        if (!(lim.lower < lim.upper)) {
            throw Error("URDF: " + what + " has lower limit >= upper limit");
        }
        if (!(lim.velocity > 0)) {
            throw Error("URDF: " + what + " has no positive velocity limit");
        }
        Eigen::Matrix3d alignment = alignment_for_axis(axis);
        pending = pending * origin;
        // aligned frame_{i-1} -> aligned frame_i (before rotation)
        Transform aligned = pending;
        aligned.rotation = previous_alignment.transpose() * pending.rotation * alignment;
        aligned.translation = previous_alignment.transpose() * pending.translation;
        model.aligned_origins_.push_back(aligned);
        model.axis_alignments_.push_back(alignment);
        previous_alignment = alignment;
        pending = Transform::identity();
        offset_since_joint = Transform::identity();

        model.joint_names_.push_back(joint->name);
        JointLimits limits;
        limits.lower = lim.lower;
        limits.upper = lim.upper;
        limits.velocity = lim.velocity;
        // Placeholder until load_acceleration_limits/set_acceleration_limits: see docs.
        limits.acceleration = 2.0 * lim.velocity;
        if (!std::isfinite(lim.effort) || lim.effort < 0)
            throw Error("URDF: " + what + " has a negative or non-finite effort limit");
        limits.torque = lim.effort;
        model.limits_.push_back(limits);
        model.link_names_.push_back(child->name);
        chain_links.push_back({child, model.dof()});
        link_offsets.push_back(Transform::identity());
    }
    if (model.dof() == 0)
        throw Error("URDF: no revolute joint between '" + base_link + "' and '" + tip_link + "'");
    model.aligned_tip_.rotation = previous_alignment.transpose() * pending.rotation;
    model.aligned_tip_.translation = previous_alignment.transpose() * pending.translation;
    model.link_names_.push_back(tip_link);

    // Inertials of every link on the chain, merged into their moved link's aligned frame.
    std::vector<MassAccumulator> accumulators(model.dof());
    for (std::size_t i = 0; i < chain_links.size(); ++i) {
        const auto& [urdf_link, model_link] = chain_links[i];
        if (!urdf_link->inertial)
            continue;
        double mass = 0;
        Eigen::Vector3d com;
        Eigen::Matrix3d inertia;
        read_inertial(*urdf_link, mass, com, inertia);
        if (model_link == 0) {
            model.base_mass_ += mass;
            continue;
        }
        const Eigen::Matrix3d to_aligned =
            model.axis_alignments_[model_link - 1].transpose() * link_offsets[i].rotation;
        const Eigen::Vector3d com_aligned =
            model.axis_alignments_[model_link - 1].transpose() * (link_offsets[i] * com);
        accumulators[model_link - 1].add(mass, com_aligned,
                                         to_aligned * inertia * to_aligned.transpose());
    }
    for (const MassAccumulator& a : accumulators)
        model.link_inertias_.push_back(a.about_centre_of_mass());

    // Collision spheres of every link on the chain, expressed in their model link's aligned frame.
    for (std::size_t i = 0; i < chain_links.size(); ++i) {
        const auto& [urdf_link, model_link] = chain_links[i];
        Eigen::Matrix3d alignment =
            model_link == 0 ? Eigen::Matrix3d::Identity() : model.axis_alignments_[model_link - 1];
        for (const auto& collision : urdf_link->collision_array) {
            if (!collision || !collision->geometry)
                continue;
            if (collision->geometry->type != urdf::Geometry::SPHERE) {
                ++model.ignored_collision_elements_;
                continue;
            }
            const auto& sphere = static_cast<const urdf::Sphere&>(*collision->geometry);
            const std::string what = "collision sphere of link '" + urdf_link->name + "'";
            if (!std::isfinite(sphere.radius) || !(sphere.radius > 0)) {
                throw Error("URDF: " + what + " has a non-positive or non-finite radius");
            }
            Transform origin = to_transform(collision->origin, what);
            Eigen::Vector3d centre_in_model_link = link_offsets[i] * origin.translation;
            CollisionSphere cs;
            cs.link_index = model_link;
            cs.link_name = urdf_link->name;
            cs.centre = centre_in_model_link;
            cs.radius = sphere.radius;
            model.collision_spheres_.push_back(cs);
            model.aligned_sphere_centres_.push_back(alignment.transpose() * centre_in_model_link);
        }
    }
    return model;
}

void RobotModel::set_acceleration_limits(const std::vector<double>& accelerations) {
    if (static_cast<int>(accelerations.size()) != dof()) {
        throw Error("acceleration limits: expected " + std::to_string(dof()) + " values, got " +
                    std::to_string(accelerations.size()));
    }
    for (int i = 0; i < dof(); ++i) {
        if (!std::isfinite(accelerations[i]) || !(accelerations[i] > 0)) {
            throw Error("acceleration limits: value " + std::to_string(i + 1) + " for joint '" +
                        joint_names_[i] + "' must be positive and finite");
        }
    }
    for (int i = 0; i < dof(); ++i)
        limits_[i].acceleration = accelerations[i];
}

void RobotModel::set_torque_limits(const std::vector<double>& torques) {
    if (static_cast<int>(torques.size()) != dof()) {
        throw Error("torque_limits: expected " + std::to_string(dof()) +
                    " values (N m, one per joint), got " + std::to_string(torques.size()));
    }
    for (int i = 0; i < dof(); ++i) {
        if (!std::isfinite(torques[i]) || !(torques[i] > 0)) {
            throw Error("torque_limits: value " + std::to_string(i + 1) + " for joint '" +
                        joint_names_[i] + "' must be positive and finite (N m)");
        }
    }
    for (int i = 0; i < dof(); ++i)
        limits_[i].torque = torques[i];
}

bool RobotModel::has_torque_limits() const {
    for (const JointLimits& l : limits_) {
        if (!(l.torque > 0))
            return false;
    }
    return true;
}

double RobotModel::moving_mass() const {
    double total = 0;
    for (const LinkInertia& l : link_inertias_)
        total += l.mass;
    return total;
}

void RobotModel::load_acceleration_limits(const std::string& yaml_path) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(yaml_path);
    } catch (const std::exception& e) {
        throw Error("acceleration limits file '" + yaml_path + "': " + e.what());
    }
    YAML::Node node = root["acceleration_limits"];
    if (!node || !node.IsSequence()) {
        throw Error("acceleration limits file '" + yaml_path +
                    "': missing sequence 'acceleration_limits'");
    }
    auto numbers = [&](const YAML::Node& list, const char* key) {
        std::vector<double> values;
        try {
            for (const auto& v : list)
                values.push_back(v.as<double>());
        } catch (const std::exception& e) {
            throw Error(std::string(key) + " in file '" + yaml_path + "': non-numeric value");
        }
        return values;
    };
    try {
        set_acceleration_limits(numbers(node, "acceleration_limits"));
        if (YAML::Node torques = root["torque_limits"]) {
            if (!torques.IsSequence())
                throw Error("'torque_limits' must be a list of N m values");
            set_torque_limits(numbers(torques, "torque_limits"));
        }
    } catch (const Error& e) {
        throw Error(std::string(e.what()) + " (file '" + yaml_path + "')");
    }
}

void RobotModel::attach_tool(const Transform& tcp_from_flange,
                             const std::vector<std::pair<Eigen::Vector3d, double>>& spheres,
                             const std::string& tool_name) {
    const Eigen::Matrix3d& r = tcp_from_flange.rotation;
    if (!r.allFinite() || !tcp_from_flange.translation.allFinite() ||
        (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
        std::abs(r.determinant() - 1.0) > 1e-9) {
        throw Error("tool '" + tool_name + "': the TCP transform must be finite and a rotation");
    }
    const int last = dof();
    const Eigen::Matrix3d& alignment = axis_alignments_[last - 1];
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto& [centre, radius] = spheres[i];
        if (!centre.allFinite() || !std::isfinite(radius) || !(radius > 0)) {
            throw Error("tool '" + tool_name + "': sphere " + std::to_string(i) +
                        " needs a finite centre and a positive, finite radius");
        }
        // Flange frame -> aligned frame of the last joint -> that link's URDF frame.
        const Eigen::Vector3d aligned = aligned_tip_ * centre;
        CollisionSphere sphere;
        sphere.link_index = last;
        sphere.link_name = tool_name;
        sphere.centre = alignment * aligned;
        sphere.radius = radius;
        collision_spheres_.push_back(sphere);
        aligned_sphere_centres_.push_back(aligned);
    }
    aligned_tip_ = aligned_tip_ * tcp_from_flange;
}

bool RobotModel::within_limits(const double* q, double tolerance) const {
    for (int i = 0; i < dof(); ++i) {
        if (!(q[i] >= limits_[i].lower - tolerance && q[i] <= limits_[i].upper + tolerance)) {
            return false;
        }
    }
    return true;
}

}  // namespace trajswarm
