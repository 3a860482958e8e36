#include "robot_command.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "kuka_axes.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/robot/inverse_kinematics.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm::cli {
namespace {

struct RobotOptions {
    std::string urdf = default_robot_urdf();
    std::string limits;  // empty: the shipped KR15 limits when the URDF is the shipped one
    std::string base_link = "base_link";
    std::string tip_link = "tool0";
    std::string joints;
    std::string pose;
    bool degrees = false;  // info: limits in degrees instead of radians
    bool kuka = false;     // fk/ik: joints are KUKA axes A1-A6 in degrees
    std::string kuka_map;  // empty: <urdf folder>/<urdf stem>_kuka.yaml
    std::string tool;      // "x,y,z[,qw,qx,qy,qz]": the TCP in the flange frame (scenario tool.tcp)
};

KukaAxisMap load_kuka_map(const RobotOptions& o, const RobotModel& model) {
    return KukaAxisMap::load(
        o.kuka_map.empty() ? KukaAxisMap::default_path_for(o.urdf) : o.kuka_map, model);
}

RobotModel load_robot(const RobotOptions& o) {
    RobotModel model = RobotModel::from_urdf_file(o.urdf, o.base_link, o.tip_link);
    if (!o.limits.empty()) {
        model.load_acceleration_limits(o.limits);
    } else if (o.urdf == default_robot_urdf()) {
        model.load_acceleration_limits(default_robot_limits());
    }
    if (!o.tool.empty()) {
        // Poses in and out are then the TCP's, as in a scenario with a `tool:`.
        const std::size_t count = std::count(o.tool.begin(), o.tool.end(), ',') + 1;
        if (count != 3 && count != 7)
            throw UsageError("--tool: expected x,y,z or x,y,z,qw,qx,qy,qz, got " +
                             std::to_string(count) + " value(s)");
        const std::vector<double> v = parse_number_list(o.tool, count, "--tool");
        Transform tcp;
        tcp.translation = Eigen::Vector3d(v[0], v[1], v[2]);
        if (count == 7) {
            const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
            if (q.norm() < 1e-9)
                throw UsageError("--tool: the quaternion (qw,qx,qy,qz) has zero norm");
            tcp.rotation = q.normalized().toRotationMatrix();
        }
        model.attach_tool(tcp, {});
    }
    return model;
}

void add_robot_options(CLI::App* sub, RobotOptions& o) {
    sub->add_option("--urdf", o.urdf, "robot description (default: the shipped KUKA KR15)");
    sub->add_option("--limits", o.limits,
                    "YAML file with acceleration_limits (default: the KR15's, for the KR15)");
    sub->add_option("--base-link", o.base_link, "first link of the chain")->capture_default_str();
    sub->add_option("--tip-link", o.tip_link, "flange link of the chain")->capture_default_str();
    sub->add_option("--tool", o.tool,
                    "TCP in the flange frame, x,y,z[,qw,qx,qy,qz] (a scenario's tool.tcp): poses "
                    "are the TCP's");
    sub->add_option("--kuka-map", o.kuka_map,
                    "URDF joints <-> KUKA A1-A6 mapping (default: <urdf stem>_kuka.yaml beside "
                    "the URDF)");
}

int run_info(const RobotOptions& o) {
    const RobotModel model = load_robot(o);
    std::cout << "robot: " << model.name() << " (" << model.dof() << " revolute joints, "
              << model.base_link() << " -> " << model.tip_link() << ")\n";
    // Radians by default, like every input; --degrees for KUKA-style data sheets.
    const double angle = o.degrees ? 180 / M_PI : 1.0;
    std::cout << (o.degrees ? "joint        lower(deg)  upper(deg)  vel(deg/s)  acc(deg/s^2)\n"
                            : "joint        lower(rad)  upper(rad)  vel(rad/s)  acc(rad/s^2)\n");
    char line[160];
    for (int j = 0; j < model.dof(); ++j) {
        const auto& l = model.limits()[j];
        std::snprintf(line, sizeof line,
                      o.degrees ? "%-12s %10.2f  %10.2f  %10.1f  %12.1f\n"
                                : "%-12s %10.4f  %10.4f  %10.4f  %12.2f\n",
                      model.joint_names()[j].c_str(), l.lower * angle, l.upper * angle,
                      l.velocity * angle, l.acceleration * angle);
        std::cout << line;
    }
    const std::string map_path =
        o.kuka_map.empty() ? KukaAxisMap::default_path_for(o.urdf) : o.kuka_map;
    std::error_code ec;
    if (std::filesystem::is_regular_file(map_path, ec)) {
        const KukaAxisMap map = KukaAxisMap::load(map_path, model);
        std::cout << "KUKA axes (" << map_path << "):";
        for (std::size_t i = 0; i < map.axes().size(); ++i)
            std::cout << (i ? ", " : " ") << map.describe(map.axes()[i]);
        std::cout << "\n";
    } else {
        std::cout << "KUKA axes: no mapping file (" << map_path << ")\n";
    }
    std::cout << "collision spheres: " << model.collision_spheres().size();
    if (model.ignored_collision_elements() > 0) {
        std::cout << " (" << model.ignored_collision_elements()
                  << " non-sphere collision elements ignored)";
    }
    std::cout << "\n";
    try {
        InverseKinematics ik(model);
        const auto& g = ik.geometry();
        std::snprintf(line, sizeof line,
                      "link lengths (m): shoulder height %.4f, shoulder offset %.4f, upper arm "
                      "%.4f, forearm %.4f, wrist to flange %.4f, lateral offset %.4f\n",
                      g.shoulder_height, g.shoulder_offset, g.upper_arm, g.forearm,
                      g.wrist_to_flange, g.lateral_offset);
        std::cout << line << "inverse kinematics: closed form (spherical wrist)\n";
    } catch (const Error& e) {
        std::cout << "inverse kinematics: not available: " << e.what() << "\n";
    }
    return 0;
}

int run_fk(const RobotOptions& o) {
    const RobotModel model = load_robot(o);
    std::vector<double> q =
        parse_number_list(o.joints, static_cast<std::size_t>(model.dof()), "--joints");
    if (o.kuka)
        q = load_kuka_map(o, model).joints_from_axes_deg(q);
    if (!model.within_limits(q.data())) {
        spdlog::warn("joint vector is outside the joint limits");
    }
    KinematicsData data(model);
    forward_kinematics(model, q.data(), data);
    compute_jacobian(model, data);
    const Pose pose = Pose::from_transform(data.flange);
    nlohmann::ordered_json out;
    out["position"] = {pose.position.x(), pose.position.y(), pose.position.z()};
    out["quaternion"] = {pose.orientation.w(), pose.orientation.x(), pose.orientation.y(),
                         pose.orientation.z()};
    out["manipulability"] = manipulability(data);
    std::cout << out.dump() << "\n";
    return 0;
}

int run_ik(const RobotOptions& o) {
    const RobotModel model = load_robot(o);
    const std::vector<double> v = parse_number_list(o.pose, 7, "--pose");
    Eigen::Quaterniond quat(v[3], v[4], v[5], v[6]);
    if (quat.norm() < 1e-9)
        throw UsageError("--pose: the quaternion (qw,qx,qy,qz) has zero norm");
    Pose pose;
    pose.position = Eigen::Vector3d(v[0], v[1], v[2]);
    pose.orientation = quat.normalized();
    const InverseKinematics ik(model);
    IkSolutionSet set;
    ik.solve(pose.to_transform(), set);
    std::optional<KukaAxisMap> map;
    if (o.kuka)
        map = load_kuka_map(o, model);
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (int s = 0; s < set.count; ++s) {
        for (const auto& q : ik.equivalents(set.solutions[s].joints)) {
            const std::vector<double> joints(q.begin(), q.end());
            if (map) {
                out.push_back({{"axes_deg", map->axes_deg_from_joints(joints)},
                               {"branch", set.solutions[s].branch.to_string()}});
            } else {
                out.push_back(
                    {{"joints", joints}, {"branch", set.solutions[s].branch.to_string()}});
            }
        }
    }
    if (out.empty())
        spdlog::warn("pose is unreachable within the joint limits: no solution");
    std::cout << out.dump() << "\n";
    return 0;
}

}  // namespace

void add_robot_command(CLI::App& app, std::function<int()>& action) {
    auto options = std::make_shared<RobotOptions>();
    CLI::App* robot = app.add_subcommand("robot", "inspect a robot model and its kinematics");
    robot->require_subcommand(1);

    CLI::App* info = robot->add_subcommand("info", "joints, limits, link lengths");
    add_robot_options(info, *options);
    info->add_flag("--degrees", options->degrees,
                   "limits in degrees (deg, deg/s, deg/s^2) instead of radians");
    info->callback([options, &action] { action = [options] { return run_info(*options); }; });

    CLI::App* fk = robot->add_subcommand("fk", "forward kinematics: flange pose as JSON");
    add_robot_options(fk, *options);
    fk->add_option("--joints", options->joints,
                   "q1,...,q6 in radians (with --kuka: A1,...,A6 in degrees)")
        ->required();
    fk->add_flag("--kuka", options->kuka, "--joints are KUKA axes A1-A6 in degrees");
    fk->callback([options, &action] { action = [options] { return run_fk(*options); }; });

    CLI::App* ik = robot->add_subcommand("ik", "inverse kinematics: every solution as JSON");
    add_robot_options(ik, *options);
    ik->add_option("--pose", options->pose, "x,y,z,qw,qx,qy,qz (metres, unit quaternion)")
        ->required();
    ik->add_flag("--kuka", options->kuka,
                 "print KUKA axes A1-A6 in degrees (\"axes_deg\") instead of joints in radians");
    ik->callback([options, &action] { action = [options] { return run_ik(*options); }; });
}

}  // namespace trajswarm::cli
