// Scenario loading: reads the YAML document and the robot files it names, then parses and validates
// everything from those strings alone (a DDS request carries nothing else). Every message names the
// scenario, the field path (e.g. "vias[1].orientation") or the pose, and the YAML line.
#include "trajswarm/problem/scenario.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "scenario_sections.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm {
namespace {
using namespace scenario_detail;

// The top-level mapping of a scenario document.
YAML::Node load_document(const Reader& reader, const std::string& yaml) {
    YAML::Node root;
    try {
        root = YAML::Load(yaml);
    } catch (const YAML::Exception& e) {
        reader.fail_plain(std::string("YAML syntax error: ") + e.what());
    }
    if (!root.IsMap())
        reader.fail_plain("the document must be a mapping of the top-level keys");
    return root;
}

}  // namespace

Payload tip_payload(const Scenario& scenario) {
    if (!scenario.has_tool)
        return Payload{};
    // Flange -> TCP: the model's tip frame is the TCP once the tool is mounted.
    const Transform tcp_from_flange_inverse = scenario.tool.tcp_from_flange.inverse();
    Payload p = scenario.tool.payload;
    p.centre_of_mass = tcp_from_flange_inverse * scenario.tool.payload.centre_of_mass;
    const Eigen::Matrix3d& r = tcp_from_flange_inverse.rotation;
    p.inertia = r * scenario.tool.payload.inertia * r.transpose();
    return p;
}

RobotModelFiles find_robot_model(const std::string& name,
                                 const std::vector<std::string>& search_path) {
    const bool plain = !name.empty() && name != "." && name != ".." &&
                       std::all_of(name.begin(), name.end(), [](unsigned char c) {
                           return std::isalnum(c) || c == '_' || c == '-' || c == '.';
                       });
    if (!plain) {
        throw Error("'" + name +
                    "' is not a model name (letters, digits, '_', '-', '.'; to give a file, use "
                    "robot.urdf)");
    }
    auto exists = [](const std::string& file) { return std::ifstream(file).good(); };
    std::set<std::string> known;
    std::string searched;
    for (const std::string& directory : search_path) {
        const std::string folder = directory + "/" + name + "/";
        if (exists(folder + name + ".urdf")) {
            RobotModelFiles files;
            files.urdf = folder + name + ".urdf";
            if (exists(folder + name + "_limits.yaml"))
                files.limits = folder + name + "_limits.yaml";
            return files;
        }
        searched += (searched.empty() ? "" : ", ") + directory;
        std::error_code error;
        for (std::filesystem::directory_iterator it(directory, error), end; !error && it != end;
             it.increment(error)) {
            const std::string candidate = it->path().filename().string();
            if (exists(it->path().string() + "/" + candidate + ".urdf"))
                known.insert(candidate);
        }
    }
    std::string list;
    for (const std::string& k : known)
        list += (list.empty() ? "" : ", ") + k;
    throw Error("no robot model '" + name + "' (looked for " + name + "/" + name +
                ".urdf in: " + (searched.empty() ? "no directory" : searched) +
                "; known models: " + (list.empty() ? "none" : list) +
                "; more directories: TRAJSWARM_ROBOT_PATH, colon-separated)");
}

ScenarioSources read_scenario_sources(const std::string& path,
                                      const std::vector<std::string>& robot_search_path) {
    const Reader reader(path);
    auto read_text = [&](const std::string& file, const std::string& field) {
        std::ifstream in(file, std::ios::binary);
        if (!in) {
            if (field.empty())
                reader.fail_plain("cannot open the file");
            reader.fail(field, "cannot open '" + file + "'");
        }
        std::ostringstream text;
        text << in.rdbuf();
        return text.str();
    };

    ScenarioSources sources;
    sources.label = path;
    sources.yaml = read_text(path, "");

    const YAML::Node root = load_document(reader, sources.yaml);
    const YAML::Node robot = reader.required(root, "", "robot");
    reader.expect_map(robot, "robot");

    const std::size_t slash = path.find_last_of('/');
    const std::string folder = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    auto resolve = [&](const std::string& file) {
        return !file.empty() && file[0] == '/' ? file : folder + file;
    };

    // The robot: a URDF file (relative to the scenario's folder) or a model found by name.
    std::string limits_file;
    if (const YAML::Node model = robot["model"]) {
        if (robot["urdf"])
            reader.fail("robot",
                        "give either 'model' (a robot found by name) or 'urdf' (a file), "
                        "not both");
        RobotModelFiles files;
        try {
            files = find_robot_model(reader.name(model, "robot.model"), robot_search_path);
        } catch (const Error& e) {
            reader.fail("robot.model", e.what(), model);
        }
        sources.urdf_xml = read_text(files.urdf, "robot.model");
        limits_file = files.limits;
    } else {
        const std::string urdf = reader.name(reader.required(robot, "robot", "urdf"), "robot.urdf");
        sources.urdf_xml = read_text(resolve(urdf), "robot.urdf");
    }
    if (const YAML::Node limits = robot["limits"])
        limits_file = resolve(reader.name(limits, "robot.limits"));

    if (!limits_file.empty()) {
        const std::string file = limits_file;
        sources.limits_file = file;
        const std::string text = read_text(file, "robot.limits");
        const std::string field = "robot.limits ('" + file + "')";
        YAML::Node limits_root;
        try {
            limits_root = YAML::Load(text);
        } catch (const YAML::Exception& e) {
            reader.fail(field, std::string("YAML syntax error: ") + e.what());
        }
        if (!limits_root.IsMap())
            reader.fail(field, "expected a mapping with 'acceleration_limits'");
        const YAML::Node values = limits_root["acceleration_limits"];
        if (!values || !values.IsSequence())
            reader.fail(field, "missing list 'acceleration_limits'", limits_root);
        for (std::size_t i = 0; i < values.size(); ++i) {
            sources.acceleration_limits.push_back(
                reader.positive(values[i], field + ": " + index_path("acceleration_limits", i)));
        }
        if (const YAML::Node torques = limits_root["torque_limits"]) {
            if (!torques.IsSequence())
                reader.fail(field, "'torque_limits' must be a list (N m)", torques);
            for (std::size_t i = 0; i < torques.size(); ++i) {
                sources.torque_limits.push_back(
                    reader.positive(torques[i], field + ": " + index_path("torque_limits", i)));
            }
        }
    }
    return sources;
}

namespace {

// name, description and algorithm. The algorithm is checked against the engines by the planner
// (choose_algorithm): the problem knows none.
void parse_identity(const Reader& reader, const YAML::Node& root, Scenario& scenario) {
    scenario.name = reader.name(reader.required(root, "", "name"), "name");
    if (const YAML::Node description = root["description"])
        scenario.description = reader.text(description, "description");
    if (const YAML::Node algorithm = root["algorithm"])
        scenario.algorithm = reader.name(algorithm, "algorithm");
}

// robot: the file paths were resolved by read_scenario_sources; only the chain ends matter here.
// Then the model itself, which must have 6 joints.
void parse_robot(const Reader& reader, const YAML::Node& root, Scenario& scenario) {
    if (const YAML::Node robot = root["robot"]) {
        reader.expect_map(robot, "robot");
        reader.check_keys(robot, "robot", {"model", "urdf", "limits", "base_link", "tip_link"});
        for (const char* file : {"model", "urdf", "limits"}) {
            if (const YAML::Node value = robot[file])
                reader.text(value, join_path("robot", file));
        }
        if (const YAML::Node base = robot["base_link"])
            scenario.base_link = reader.name(base, "robot.base_link");
        if (const YAML::Node tip = robot["tip_link"])
            scenario.tip_link = reader.name(tip, "robot.tip_link");
    }
    scenario.robot = build_robot(reader, scenario.sources, scenario.base_link, scenario.tip_link);
    if (scenario.robot.dof() != 6) {
        reader.fail("robot.urdf", "the chain has " + std::to_string(scenario.robot.dof()) +
                                      " joints; the planner needs 6");
    }
}

// tool: attached to the robot's flange (its spheres join the robot's).
void parse_tool_section(const Reader& reader, const YAML::Node& root, Scenario& scenario) {
    const YAML::Node tool = root["tool"];
    if (!tool)
        return;
    scenario.tool = parse_tool(reader, tool);
    scenario.has_tool = true;
    try {
        scenario.robot.attach_tool(scenario.tool.tcp_from_flange, scenario.tool.spheres,
                                   scenario.tool.name);
    } catch (const Error& e) {
        reader.fail("tool", e.what(), tool);
    }
}

// enforce_torque_limits: true or false; true needs a torque limit on every joint.
void parse_enforce_torque_limits(const Reader& reader, const YAML::Node& root, Scenario& scenario) {
    const YAML::Node enforce = root["enforce_torque_limits"];
    if (!enforce)
        return;
    const std::string value =
        enforce.IsScalar() && enforce.Tag() != "!" ? enforce.Scalar() : std::string();
    if (value != "true" && value != "false") {
        reader.fail("enforce_torque_limits",
                    "expected true or false, got " +
                        (value.empty() ? std::string("something else") : "'" + value + "'"),
                    enforce);
    }
    scenario.enforce_torque_limits = value == "true";
    if (scenario.enforce_torque_limits && !scenario.robot.has_torque_limits()) {
        reader.fail("enforce_torque_limits",
                    "the robot has no torque limit on every joint (none in `torque_limits:` "
                    "of the robot.limits file, or of a DDS request, and no positive <limit "
                    "effort> in the URDF)",
                    enforce);
    }
}

std::unique_ptr<InverseKinematics> make_inverse_kinematics(const Reader& reader,
                                                           const RobotModel& robot) {
    try {
        return std::make_unique<InverseKinematics>(robot);
    } catch (const Error& e) {
        reader.fail("robot.urdf", e.what());
    }
}

// start.joints: within the limits; the pose is their forward kinematics, the branch theirs (a
// branch written beside them must be that one).
PoseEntry parse_start_joints(const Reader& reader, const YAML::Node& start,
                             const InverseKinematics& ik, Scenario& scenario) {
    const RobotModel& robot = scenario.robot;
    const YAML::Node joints = start["joints"];
    if (start["position"] || start["orientation"])
        reader.fail("start", "give either joints or position/orientation, not both", start);
    const std::vector<double> q = reader.numbers(joints, "start.joints", 6, "radians");
    for (int j = 0; j < 6; ++j) {
        const JointLimits& limits = robot.limits()[j];
        if (q[j] < limits.lower || q[j] > limits.upper) {
            reader.fail(index_path("start.joints", static_cast<std::size_t>(j)),
                        format_number(q[j]) + " rad is outside the limits [" +
                            format_number(limits.lower) + ", " + format_number(limits.upper) +
                            "] of joint '" + robot.joint_names()[j] + "'",
                        joints);
        }
        scenario.start_joints[j] = q[j];
    }
    PoseEntry entry;
    entry.name = "start";
    entry.field = "start";
    KinematicsData data(robot);
    forward_kinematics(robot, scenario.start_joints.data(), data);
    entry.pose = Pose::from_transform(data.flange);
    scenario.branch = ik.branch_of(scenario.start_joints.data());
    if (const YAML::Node branch = start["branch"]) {
        const IkBranch written = parse_branch(reader, branch, "start.branch");
        if (written != scenario.branch) {
            reader.fail("start.branch",
                        "'" + written.to_string() + "' is not the branch of start.joints ('" +
                            scenario.branch.to_string() + "')",
                        branch);
        }
    }
    return entry;
}

// start as a pose: it needs its branch; the joints are IK's nearest solution to zero on it.
PoseEntry parse_start_pose(const Reader& reader, const YAML::Node& start,
                           const InverseKinematics& ik, Scenario& scenario) {
    if (!start["position"] && !start["orientation"])
        reader.fail("start", "missing required field: joints, or position and orientation", start);
    PoseEntry entry = parse_pose(reader, start, "start", "start");
    if (!entry.has_branch)
        reader.fail("start.branch", "missing required field (a start pose needs its branch)",
                    start);
    scenario.branch = entry.branch;
    const IkNearest nearest =
        ik.solve_nearest(entry.pose.to_transform(), Joints{}, scenario.branch);
    if (!nearest.found) {
        reader.fail_plain("the start pose is unreachable on branch " + scenario.branch.to_string() +
                          " within the joint limits (" +
                          reachable_branches(ik, entry.pose.to_transform()) + ")");
    }
    scenario.start_joints = nearest.joints;
    return entry;
}

// start: joints, or a pose with its branch.
PoseEntry parse_start(const Reader& reader, const YAML::Node& root, const InverseKinematics& ik,
                      Scenario& scenario) {
    const YAML::Node start =
        reader.required_map(root, "", "start", {"joints", "position", "orientation", "branch"});
    return start["joints"] ? parse_start_joints(reader, start, ik, scenario)
                           : parse_start_pose(reader, start, ik, scenario);
}

// vias (named, none for a direct move) and goal, after the start: the imposed poses, all on the
// start's branch.
void parse_vias_and_goal(const Reader& reader, const YAML::Node& root, const PoseEntry& start,
                         Scenario& scenario) {
    std::vector<PoseEntry> entries{start};
    // No vias (absent, `vias: []` or `vias:`): a direct move from start to goal.
    YAML::Node vias = root["vias"];
    if (!vias || vias.IsNull())
        vias = YAML::Node(YAML::NodeType::Sequence);
    if (!vias.IsSequence())
        reader.fail("vias", "expected a list of via poses (or [] for a direct move)", vias);
    std::set<std::string> via_names;
    for (std::size_t i = 0; i < vias.size(); ++i) {
        const std::string field = index_path("vias", i);
        reader.expect_map(vias[i], field);
        reader.check_keys(vias[i], field, {"name", "position", "orientation", "branch"});
        const YAML::Node name_node = reader.required(vias[i], field, "name");
        const std::string name = reader.name(name_node, join_path(field, "name"));
        if (name == "start" || name == "goal")
            reader.fail(join_path(field, "name"), "'" + name + "' is reserved", name_node);
        if (!via_names.insert(name).second)
            reader.fail(join_path(field, "name"), "duplicate via name '" + name + "'", name_node);
        entries.push_back(parse_pose(reader, vias[i], field, name));
    }
    const YAML::Node goal =
        reader.required_map(root, "", "goal", {"position", "orientation", "branch"});
    entries.push_back(parse_pose(reader, goal, "goal", "goal"));
    for (const PoseEntry& entry : entries) {
        if (entry.has_branch && entry.branch != scenario.branch) {
            reader.fail(join_path(entry.field, "branch"),
                        "'" + entry.branch.to_string() +
                            "' differs from the start configuration's branch '" +
                            scenario.branch.to_string() + "' (the path keeps one branch)",
                        entry.branch_node);
        }
        scenario.imposed.push_back(ImposedPose{entry.name, entry.pose});
        scenario.path.imposed.push_back(entry.pose);
    }
}

// path: degree, free control points, samples, the workspace box and the weight range; then the
// whole layout checked by building it.
void parse_path(const Reader& reader, const YAML::Node& root, Scenario& scenario) {
    const YAML::Node path = reader.required_map(
        root, "", "path",
        {"degree", "free_control_points", "samples", "workspace", "weight_range"});
    if (const YAML::Node degree = path["degree"]) {
        scenario.path.degree =
            reader.integer(degree, "path.degree", NurbsCurve::kMinDegree, NurbsCurve::kMaxDegree);
    }
    scenario.path.free_control_points =
        reader.integer(reader.required(path, "path", "free_control_points"),
                       "path.free_control_points", 0, kMaxScenarioFreeControlPoints);
    if (const YAML::Node samples = path["samples"]) {
        scenario.samples =
            reader.integer(samples, "path.samples", kMinScenarioSamples, kMaxScenarioSamples);
    }
    const YAML::Node workspace = reader.required_map(path, "path", "workspace", {"min", "max"});
    scenario.path.workspace_min =
        reader.vector3(reader.required(workspace, "path.workspace", "min"), "path.workspace.min",
                       "x, y, z in metres");
    scenario.path.workspace_max =
        reader.vector3(reader.required(workspace, "path.workspace", "max"), "path.workspace.max",
                       "x, y, z in metres");
    for (int axis = 0; axis < 3; ++axis) {
        if (scenario.path.workspace_min[axis] > scenario.path.workspace_max[axis]) {
            reader.fail("path.workspace",
                        std::string("min exceeds max on ") + "xyz"[axis] + " (" +
                            format_number(scenario.path.workspace_min[axis]) + " > " +
                            format_number(scenario.path.workspace_max[axis]) + ")",
                        workspace);
        }
    }
    if (const YAML::Node range = path["weight_range"]) {
        const std::vector<double> w = reader.numbers(range, "path.weight_range", 2, "min, max");
        if (!(w[0] > 0.0 && w[0] <= w[1])) {
            reader.fail("path.weight_range",
                        "need 0 < min <= max, got [" + format_number(w[0]) + ", " +
                            format_number(w[1]) + "]",
                        range);
        }
        scenario.path.weight_min = w[0];
        scenario.path.weight_max = w[1];
    }
    try {
        const PathModel model(scenario.path);
        scenario.path = model.spec();  // orientations normalised
    } catch (const Error& e) {
        reader.fail("path", e.what(), path);
    }
}

// A section of non-negative numbers, each optional (weights, penalties): every key present is
// read into its target; any other key is refused.
struct NumberField {
    const char* key;
    double* target;
};
void parse_non_negative_section(const Reader& reader, const YAML::Node& root, const char* section,
                                const std::vector<NumberField>& fields) {
    const YAML::Node node = root[section];
    if (!node)
        return;
    reader.expect_map(node, section);
    std::vector<const char*> keys;
    for (const NumberField& field : fields)
        keys.push_back(field.key);
    reader.check_keys(node, section, keys);
    for (const NumberField& field : fields) {
        if (const YAML::Node value = node[field.key])
            *field.target = reader.non_negative(value, join_path(section, field.key));
    }
}

// weights and penalties of the cost.
void parse_cost_terms(const Reader& reader, const YAML::Node& root, Scenario& scenario) {
    CostWeights& w = scenario.weights;
    parse_non_negative_section(reader, root, "weights",
                               {{"execution_time", &w.execution_time},
                                {"joint_distance", &w.joint_distance},
                                {"cartesian_length", &w.cartesian_length},
                                {"singularity", &w.singularity},
                                {"obstacle", &w.obstacle}});
    PenaltySettings& p = scenario.penalties;
    parse_non_negative_section(reader, root, "penalties",
                               {{"manipulability_threshold", &p.manipulability_threshold},
                                {"clearance_margin", &p.clearance_margin},
                                {"unreachable", &p.unreachable},
                                {"joint_limit", &p.joint_limit},
                                {"collision", &p.collision}});
}

// An obstacle's allowed contacts must name links of the robot (or of its tool's spheres).
void check_allowed_contacts(const Reader& reader, const RobotModel& robot, const Obstacle& obstacle,
                            const YAML::Node& node, const std::string& field) {
    std::vector<std::string> links = robot.link_names();
    for (const CollisionSphere& sphere : robot.collision_spheres()) {
        if (std::find(links.begin(), links.end(), sphere.link_name) == links.end())
            links.push_back(sphere.link_name);
    }
    for (std::size_t k = 0; k < obstacle.allowed_links.size(); ++k) {
        const std::string& link = obstacle.allowed_links[k];
        if (std::find(links.begin(), links.end(), link) != links.end())
            continue;
        std::string list;
        for (const std::string& l : links)
            list += (list.empty() ? "" : ", ") + l;
        reader.fail(index_path(join_path(field, "allowed_contacts"), k),
                    "'" + link + "' is not a link of the robot (links: " + list + ")",
                    node["allowed_contacts"]);
    }
}

// obstacles: a list (or nothing), names unique.
void parse_obstacles(const Reader& reader, const YAML::Node& root, Scenario& scenario) {
    const YAML::Node obstacles = root["obstacles"];
    if (!obstacles || obstacles.IsNull())
        return;
    if (!obstacles.IsSequence())
        reader.fail("obstacles", "expected a list of obstacles", obstacles);
    std::set<std::string> names;
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
        const std::string field = index_path("obstacles", i);
        Obstacle obstacle = parse_obstacle(reader, obstacles[i], field);
        if (!names.insert(obstacle.name).second) {
            reader.fail(join_path(field, "name"), "duplicate obstacle name '" + obstacle.name + "'",
                        obstacles[i]["name"]);
        }
        check_allowed_contacts(reader, scenario.robot, obstacle, obstacles[i], field);
        scenario.obstacles.push_back(std::move(obstacle));
    }
}

// The imposed poses on the start branch: on one branch the arm's shape at a pose is unique (2pi
// equivalents move no link), so an unreachable or colliding imposed pose dooms every path.
void check_imposed_poses(const Reader& reader, const InverseKinematics& ik, Scenario& scenario) {
    const RobotModel& robot = scenario.robot;
    const double margin = scenario.penalties.clearance_margin;
    check_clear(reader, robot, scenario.obstacles, scenario.start_joints.data(),
                "start configuration", margin, scenario.warnings);
    for (std::size_t i = 1; i < scenario.imposed.size(); ++i) {
        const ImposedPose& imposed = scenario.imposed[i];
        const std::string what =
            imposed.name == "goal" ? std::string("the goal") : "via '" + imposed.name + "'";
        const Transform target = imposed.pose.to_transform();
        const IkNearest nearest = ik.solve_nearest(target, scenario.start_joints, scenario.branch);
        if (!nearest.found) {
            reader.fail_plain(what + " is unreachable on branch " + scenario.branch.to_string() +
                              " within the joint limits (" + reachable_branches(ik, target) + ")");
        }
        check_clear(reader, robot, scenario.obstacles, nearest.joints.data(),
                    (imposed.name == "goal" ? std::string("goal") : "via '" + imposed.name + "'") +
                        " configuration",
                    margin, scenario.warnings);
    }
}

}  // namespace

// One parser a section, in the order a reader meets them; each later one may use what the
// earlier ones built (the robot, its IK, the start branch).
Scenario build_scenario(const ScenarioSources& sources) {
    const Reader reader(sources.label);
    const YAML::Node root = load_document(reader, sources.yaml);
    reader.check_keys(root, "",
                      {"name", "description", "robot", "tool", "start", "goal", "vias", "path",
                       "weights", "penalties", "obstacles", "enforce_torque_limits", "algorithm"});
    Scenario scenario;
    scenario.sources = sources;
    parse_identity(reader, root, scenario);
    parse_robot(reader, root, scenario);
    parse_tool_section(reader, root, scenario);
    parse_enforce_torque_limits(reader, root, scenario);
    const std::unique_ptr<InverseKinematics> ik = make_inverse_kinematics(reader, scenario.robot);
    const PoseEntry start = parse_start(reader, root, *ik, scenario);
    parse_vias_and_goal(reader, root, start, scenario);
    parse_path(reader, root, scenario);
    parse_cost_terms(reader, root, scenario);
    parse_obstacles(reader, root, scenario);
    check_imposed_poses(reader, *ik, scenario);
    return scenario;
}

}  // namespace trajswarm
