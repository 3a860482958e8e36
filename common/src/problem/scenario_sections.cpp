// The sections of a scenario (scenario_sections.hpp).
#include "scenario_sections.hpp"

#include <string>
#include <utility>
#include <vector>

namespace trajswarm::scenario_detail {

IkBranch parse_branch(const Reader& reader, const YAML::Node& node, const std::string& field) {
    const std::string label = reader.text(node, field);
    try {
        return IkBranch::from_string(label);
    } catch (const Error& e) {
        reader.fail(field, e.what(), node);
    }
}

PoseEntry parse_pose(const Reader& reader, const YAML::Node& node, const std::string& field,
                     std::string name) {
    PoseEntry entry;
    entry.name = std::move(name);
    entry.field = field;
    entry.pose.position = reader.vector3(reader.required(node, field, "position"),
                                         join_path(field, "position"), "x, y, z in metres");
    entry.pose.orientation = reader.quaternion(reader.required(node, field, "orientation"),
                                               join_path(field, "orientation"));
    if (const YAML::Node branch = node["branch"]) {
        entry.has_branch = true;
        entry.branch = parse_branch(reader, branch, join_path(field, "branch"));
        entry.branch_node = branch;
    }
    return entry;
}

// tool: {name, tcp: {position, orientation}, spheres: [{position, radius}, ...]}
ToolSpec parse_tool(const Reader& reader, const YAML::Node& node) {
    reader.expect_map(node, "tool");
    reader.check_keys(node, "tool", {"name", "tcp", "spheres", "payload"});
    ToolSpec tool;
    if (const YAML::Node name = node["name"])
        tool.name = reader.name(name, "tool.name");
    const YAML::Node tcp = reader.required_map(node, "tool", "tcp", {"position", "orientation"});
    tool.tcp_from_flange.translation =
        reader.vector3(reader.required(tcp, "tool.tcp", "position"), "tool.tcp.position",
                       "x, y, z in metres, in the flange frame");
    if (const YAML::Node orientation = tcp["orientation"]) {
        tool.tcp_from_flange.rotation =
            reader.quaternion(orientation, "tool.tcp.orientation").toRotationMatrix();
    }
    const YAML::Node spheres = reader.required(node, "tool", "spheres");
    if (!spheres.IsSequence() || spheres.size() == 0) {
        reader.fail("tool.spheres",
                    "expected a list of at least one collision sphere (the tool's volume is "
                    "checked against the obstacles; a thin tool needs a small sphere at its tip)",
                    spheres);
    }
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const std::string field = index_path("tool.spheres", i);
        reader.expect_map(spheres[i], field);
        reader.check_keys(spheres[i], field, {"position", "radius"});
        const Eigen::Vector3d centre =
            reader.vector3(reader.required(spheres[i], field, "position"),
                           join_path(field, "position"), "x, y, z in metres, in the flange frame");
        const double radius = reader.positive(reader.required(spheres[i], field, "radius"),
                                              join_path(field, "radius"));
        tool.spheres.emplace_back(centre, radius);
    }
    if (const YAML::Node payload = node["payload"]) {
        reader.expect_map(payload, "tool.payload");
        reader.check_keys(payload, "tool.payload", {"mass", "centre_of_mass", "inertia"});
        tool.payload.mass = reader.non_negative(reader.required(payload, "tool.payload", "mass"),
                                                "tool.payload.mass");
        if (const YAML::Node com = payload["centre_of_mass"]) {
            tool.payload.centre_of_mass = reader.vector3(com, "tool.payload.centre_of_mass",
                                                         "x, y, z in metres, in the flange frame");
        }
        if (const YAML::Node inertia = payload["inertia"]) {
            // [ixx, iyy, izz, ixy, ixz, iyz] about the centre of mass, kg m^2.
            const std::vector<double> i =
                reader.numbers(inertia, "tool.payload.inertia", 6, "ixx, iyy, izz, ixy, ixz, iyz");
            tool.payload.inertia << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
        }
        try {
            validate_payload(tool.payload);
        } catch (const Error& e) {
            reader.fail("tool.payload", e.what(), payload);
        }
    }
    return tool;
}

RobotModel build_robot(const Reader& reader, const ScenarioSources& sources,
                       const std::string& base_link, const std::string& tip_link) {
    if (sources.urdf_xml.empty())
        reader.fail("robot.urdf", "the sources carry no URDF content");
    RobotModel robot;
    try {
        robot = RobotModel::from_urdf_string(sources.urdf_xml, base_link, tip_link);
    } catch (const Error& e) {
        reader.fail("robot.urdf", e.what());
    }
    // Each independently: a DDS request may carry torque limits without acceleration limits.
    try {
        if (!sources.acceleration_limits.empty())
            robot.set_acceleration_limits(sources.acceleration_limits);
        if (!sources.torque_limits.empty())
            robot.set_torque_limits(sources.torque_limits);
    } catch (const Error& e) {
        reader.fail("robot.limits", e.what());
    }
    return robot;
}

// Branches on which the pose is reachable within the limits, for the unreachable message.
std::string reachable_branches(const InverseKinematics& ik, const Transform& target) {
    IkSolutionSet set;
    ik.solve(target, set);
    std::string list;
    for (int i = 0; i < set.count; ++i)
        list += (list.empty() ? "" : ", ") + set.solutions[i].branch.to_string();
    return list.empty() ? "no branch reaches it within the limits" : "reachable on: " + list;
}

Obstacle parse_obstacle(const Reader& reader, const YAML::Node& node, const std::string& field) {
    reader.expect_map(node, field);
    Obstacle obstacle;
    obstacle.name = reader.name(reader.required(node, field, "name"), join_path(field, "name"));
    const YAML::Node shape_node = reader.required(node, field, "shape");
    const std::string shape = reader.text(shape_node, join_path(field, "shape"));
    if (shape == "sphere") {
        obstacle.shape = ObstacleShape::Sphere;
        reader.check_keys(
            node, field + " (a sphere)",
            {"name", "shape", "position", "orientation", "radius", "allowed_contacts"});
    } else if (shape == "box") {
        obstacle.shape = ObstacleShape::Box;
        reader.check_keys(node, field + " (a box)",
                          {"name", "shape", "position", "orientation", "size", "allowed_contacts"});
    } else if (shape == "cylinder") {
        obstacle.shape = ObstacleShape::Cylinder;
        reader.check_keys(
            node, field + " (a cylinder)",
            {"name", "shape", "position", "orientation", "radius", "length", "allowed_contacts"});
    } else if (shape == "plane") {
        obstacle.shape = ObstacleShape::Plane;
        reader.check_keys(node, field + " (a plane)",
                          {"name", "shape", "position", "normal", "allowed_contacts"});
    } else {
        reader.fail(join_path(field, "shape"),
                    "unknown obstacle shape '" + shape + "' (known: sphere, box, cylinder, plane)",
                    shape_node);
    }
    obstacle.pose.translation = reader.vector3(reader.required(node, field, "position"),
                                               join_path(field, "position"), "x, y, z in metres");
    if (const YAML::Node allowed = node["allowed_contacts"]) {
        const std::string allowed_field = join_path(field, "allowed_contacts");
        if (!allowed.IsSequence())
            reader.fail(allowed_field, "expected a list of link names", allowed);
        for (std::size_t i = 0; i < allowed.size(); ++i) {
            obstacle.allowed_links.push_back(reader.name(allowed[i], index_path(allowed_field, i)));
        }
    }
    if (obstacle.shape == ObstacleShape::Plane) {
        const std::string normal_field = join_path(field, "normal");
        const YAML::Node normal_node = reader.required(node, field, "normal");
        const Eigen::Vector3d normal =
            reader.vector3(normal_node, normal_field, "the outward normal, any length");
        if (!(normal.norm() > 1e-12)) {
            reader.fail(normal_field,
                        "a zero normal defines no plane (give the direction out of the solid, "
                        "e.g. [0, 0, 1] for a floor)",
                        normal_node);
        }
        obstacle.pose = plane_frame(normal, obstacle.pose.translation);
    } else if (const YAML::Node orientation = node["orientation"]) {
        obstacle.pose.rotation =
            reader.quaternion(orientation, join_path(field, "orientation")).toRotationMatrix();
    }
    if (obstacle.shape == ObstacleShape::Sphere || obstacle.shape == ObstacleShape::Cylinder) {
        obstacle.radius =
            reader.positive(reader.required(node, field, "radius"), join_path(field, "radius"));
    }
    if (obstacle.shape == ObstacleShape::Cylinder) {
        obstacle.length =
            reader.positive(reader.required(node, field, "length"), join_path(field, "length"));
    }
    if (obstacle.shape == ObstacleShape::Box) {
        const std::string size_field = join_path(field, "size");
        const YAML::Node size = reader.required(node, field, "size");
        const Eigen::Vector3d sides =
            reader.vector3(size, size_field, "full side lengths in metres");
        for (int axis = 0; axis < 3; ++axis) {
            if (!(sides[axis] > 0.0)) {
                reader.fail(index_path(size_field, static_cast<std::size_t>(axis)),
                            "must be positive, got " + format_number(sides[axis]), size);
            }
        }
        obstacle.half_extents = 0.5 * sides;
    }
    try {
        validate_obstacle(obstacle);
    } catch (const Error& e) {
        reader.fail(field, e.what(), node);
    }
    return obstacle;
}

// Fails on the first robot sphere that intersects an obstacle at configuration q (allowed
// contacts excepted); adds a warning, by name and number, for every pair inside the clearance
// margin (the optimiser cannot move an imposed pose away, so that penalty is there to stay).
void check_clear(const Reader& reader, const RobotModel& robot,
                 const std::vector<Obstacle>& obstacles, const double* q,
                 const std::string& configuration, double margin,
                 std::vector<std::string>& warnings) {
    KinematicsData data(robot);
    forward_kinematics(robot, q, data);
    const auto& spheres = robot.collision_spheres();
    for (const Obstacle& obstacle : obstacles) {
        const auto& allowed = obstacle.allowed_links;
        for (std::size_t s = 0; s < spheres.size(); ++s) {
            if (std::find(allowed.begin(), allowed.end(), spheres[s].link_name) != allowed.end())
                continue;
            const Eigen::Vector3d centre =
                collision_sphere_centre(robot, data, static_cast<int>(s));
            const double distance = signed_distance(obstacle, centre, spheres[s].radius);
            if (distance < 0.0) {
                reader.fail_plain("obstacle '" + obstacle.name + "' intersects the robot's link '" +
                                  spheres[s].link_name + "' at the " + configuration +
                                  " (penetration " + format_number(-distance) + " m)" +
                                  (obstacle.shape == ObstacleShape::Plane
                                       ? "; if the link stands on it, list the link in the "
                                         "obstacle's allowed_contacts"
                                       : ""));
            }
            if (distance < margin) {
                warnings.push_back("the " + configuration + " has link '" + spheres[s].link_name +
                                   "' " + format_number(distance) + " m from obstacle '" +
                                   obstacle.name + "', inside the clearance margin of " +
                                   format_number(margin) +
                                   " m: its penalty cannot be optimised away");
            }
        }
    }
}

}  // namespace trajswarm::scenario_detail
