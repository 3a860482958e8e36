// Scenario loading: reads the YAML document and the robot files it names, then parses and validates
// everything from those strings alone (a DDS request carries nothing else). Every message names the
// scenario, the field path (e.g. "vias[1].orientation") or the pose, and the YAML line.
#include "trajswarm/scenario.hpp"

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

#include "trajswarm/error.hpp"
#include "trajswarm/kinematics.hpp"

namespace trajswarm {
namespace {

// Below this norm a quaternion has no meaningful direction (same threshold as PathModel).
constexpr double kMinQuaternionNorm = 1e-9;

std::string join_path(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
    return parent + "[" + std::to_string(index) + "]";
}

std::string format_number(double value) {
    std::ostringstream out;
    out.precision(6);
    out << value;
    return out.str();
}

std::string lowercase(std::string text) {
    for (char& c : text)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

// Levenshtein distance, for "did you mean" hints on unknown keys.
std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

// Parses YAML nodes into checked values; every failure throws Error naming the field.
class Reader {
  public:
    explicit Reader(std::string label) : label_(std::move(label)) {}

    [[noreturn]] void fail(const std::string& field, const std::string& problem,
                           const YAML::Node& where = YAML::Node()) const {
        std::string message = "scenario '" + label_ + "': ";
        if (!field.empty())
            message += field + ": ";
        message += problem;
        if (where.IsDefined()) {
            const YAML::Mark mark = where.Mark();
            if (!mark.is_null())
                message += " (line " + std::to_string(mark.line + 1) + ")";
        }
        throw Error(message);
    }

    // Without the field path: for messages about poses and obstacles.
    [[noreturn]] void fail_plain(const std::string& problem) const {
        throw Error("scenario '" + label_ + "': " + problem);
    }

    void expect_map(const YAML::Node& node, const std::string& field) const {
        if (!node.IsMap())
            fail(field, "expected a mapping (key: value lines)", node);
    }

    // Rejects duplicate and unknown keys; lists the known ones and the closest match.
    void check_keys(const YAML::Node& map, const std::string& field,
                    std::initializer_list<const char*> known) const {
        std::set<std::string> seen;
        const std::string where = field.empty() ? "at the top level" : "in " + field;
        for (const auto& entry : map) {
            if (!entry.first.IsScalar())
                fail(field, "keys must be plain names", entry.first);
            const std::string key = entry.first.Scalar();
            if (!seen.insert(key).second)
                fail(field, "duplicate key '" + key + "'", entry.first);
            bool found = false;
            std::string list, closest;
            std::size_t closest_distance = std::numeric_limits<std::size_t>::max();
            for (const char* k : known) {
                found = found || key == k;
                list += (list.empty() ? "" : ", ") + std::string(k);
                const std::size_t d = edit_distance(lowercase(key), k);
                if (d < closest_distance) {
                    closest_distance = d;
                    closest = k;
                }
            }
            if (!found) {
                std::string problem = "unknown key '" + key + "' " + where;
                if (closest_distance <= 2)
                    problem += " (did you mean '" + closest + "'?)";
                problem += "; known keys: " + list;
                // The field is already in the sentence.
                fail("", problem, entry.first);
            }
        }
    }

    YAML::Node required(const YAML::Node& map, const std::string& field, const char* key) const {
        const YAML::Node node = map[key];
        if (!node)
            fail(join_path(field, key), "missing required field", map);
        return node;
    }

    std::string text(const YAML::Node& node, const std::string& field) const {
        if (!node.IsScalar())
            fail(field, "expected a text value", node);
        return node.Scalar();
    }

    std::string name(const YAML::Node& node, const std::string& field) const {
        const std::string value = text(node, field);
        if (value.empty())
            fail(field, "must not be empty", node);
        return value;
    }

    // A finite number from a plain scalar. yaml-cpp would accept .nan/.inf; strtod would accept
    // "nan"/"inf": both are rejected here, as are quoted strings and anything left unparsed.
    double number(const YAML::Node& node, const std::string& field) const {
        if (!node.IsScalar())
            fail(field, "expected a number", node);
        const std::string& raw = node.Scalar();
        if (node.Tag() == "!")
            fail(field, "expected a number, got the quoted text '" + raw + "'", node);
        std::string core = lowercase(raw);
        if (!core.empty() && (core[0] == '+' || core[0] == '-'))
            core.erase(0, 1);
        if (!core.empty() && core[0] == '.')
            core.erase(0, 1);
        if (core == "nan" || core == "inf" || core == "infinity")
            fail(field, "NaN or infinity is not allowed (got '" + raw + "')", node);
        errno = 0;
        char* end = nullptr;
        const double value = std::strtod(raw.c_str(), &end);
        if (raw.empty() || end != raw.c_str() + raw.size())
            fail(field, "expected a number, got '" + raw + "'", node);
        if (errno == ERANGE && std::abs(value) > 1.0)
            fail(field, "number '" + raw + "' is out of range (infinite as a double)", node);
        if (!std::isfinite(value))
            fail(field, "NaN or infinity is not allowed (got '" + raw + "')", node);
        return value;
    }

    double positive(const YAML::Node& node, const std::string& field) const {
        const double value = number(node, field);
        if (!(value > 0.0))
            fail(field, "must be positive, got " + format_number(value), node);
        return value;
    }

    double non_negative(const YAML::Node& node, const std::string& field) const {
        const double value = number(node, field);
        if (!(value >= 0.0))
            fail(field, "must not be negative, got " + format_number(value), node);
        return value;
    }

    int integer(const YAML::Node& node, const std::string& field, int min, int max) const {
        const double value = number(node, field);
        if (value != std::floor(value))
            fail(field, "expected a whole number, got " + format_number(value), node);
        if (value < min || value > max) {
            fail(field,
                 format_number(value) + " is out of range (allowed " + std::to_string(min) + ".." +
                     std::to_string(max) + ")",
                 node);
        }
        return static_cast<int>(value);
    }

    std::vector<double> numbers(const YAML::Node& node, const std::string& field, std::size_t count,
                                const char* what) const {
        if (!node.IsSequence() || node.size() != count) {
            const std::string got = node.IsSequence() ? std::to_string(node.size()) + " value(s)"
                                                      : std::string("no list");
            fail(field,
                 "expected a list of " + std::to_string(count) + " numbers (" + what + "), got " +
                     got,
                 node);
        }
        std::vector<double> values;
        for (std::size_t i = 0; i < count; ++i)
            values.push_back(number(node[i], index_path(field, i)));
        return values;
    }

    Eigen::Vector3d vector3(const YAML::Node& node, const std::string& field,
                            const char* what) const {
        const std::vector<double> v = numbers(node, field, 3, what);
        return Eigen::Vector3d(v[0], v[1], v[2]);
    }

    Eigen::Quaterniond quaternion(const YAML::Node& node, const std::string& field) const {
        const std::vector<double> v = numbers(node, field, 4, "w, x, y, z");
        Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
        if (!(q.norm() >= kMinQuaternionNorm))
            fail(field, "zero-norm quaternion", node);
        q.normalize();
        return q;
    }

  private:
    std::string label_;
};

// A pose as written in the document, before IK.
struct PoseEntry {
    std::string name;   // "start", "goal" or the via's name
    std::string field;  // "start", "goal", "vias[i]"
    Pose pose;
    bool has_branch = false;
    IkBranch branch;
    YAML::Node branch_node;
};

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
    const YAML::Node tcp = reader.required(node, "tool", "tcp");
    reader.expect_map(tcp, "tool.tcp");
    reader.check_keys(tcp, "tool.tcp", {"position", "orientation"});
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
    if (!sources.acceleration_limits.empty()) {
        try {
            robot.set_acceleration_limits(sources.acceleration_limits);
            if (!sources.torque_limits.empty())
                robot.set_torque_limits(sources.torque_limits);
        } catch (const Error& e) {
            reader.fail("robot.limits", e.what());
        }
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

    YAML::Node root;
    try {
        root = YAML::Load(sources.yaml);
    } catch (const YAML::Exception& e) {
        reader.fail_plain(std::string("YAML syntax error: ") + e.what());
    }
    if (!root.IsMap())
        reader.fail_plain("the document must be a mapping of the top-level keys");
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

Scenario build_scenario(const ScenarioSources& sources) {
    const Reader reader(sources.label);
    YAML::Node root;
    try {
        root = YAML::Load(sources.yaml);
    } catch (const YAML::Exception& e) {
        reader.fail_plain(std::string("YAML syntax error: ") + e.what());
    }
    if (!root.IsMap())
        reader.fail_plain("the document must be a mapping of the top-level keys");
    reader.check_keys(root, "",
                      {"name", "description", "robot", "tool", "start", "goal", "vias", "path",
                       "weights", "penalties", "obstacles"});

    Scenario scenario;
    scenario.sources = sources;
    scenario.name = reader.name(reader.required(root, "", "name"), "name");
    if (const YAML::Node description = root["description"])
        scenario.description = reader.text(description, "description");

    // Robot: the file paths were resolved by read_scenario_sources; only the chain ends matter.
    if (const YAML::Node robot = root["robot"]) {
        reader.expect_map(robot, "robot");
        reader.check_keys(robot, "robot", {"model", "urdf", "limits", "base_link", "tip_link"});
        if (const YAML::Node model = robot["model"])
            reader.text(model, "robot.model");
        if (const YAML::Node urdf = robot["urdf"])
            reader.text(urdf, "robot.urdf");
        if (const YAML::Node limits = robot["limits"])
            reader.text(limits, "robot.limits");
        if (const YAML::Node base = robot["base_link"])
            scenario.base_link = reader.name(base, "robot.base_link");
        if (const YAML::Node tip = robot["tip_link"])
            scenario.tip_link = reader.name(tip, "robot.tip_link");
    }
    scenario.robot = build_robot(reader, sources, scenario.base_link, scenario.tip_link);
    const RobotModel& robot = scenario.robot;
    if (robot.dof() != 6) {
        reader.fail("robot.urdf", "the chain has " + std::to_string(robot.dof()) +
                                      " joints; the planner needs 6");
    }
    if (const YAML::Node tool = root["tool"]) {
        scenario.tool = parse_tool(reader, tool);
        scenario.has_tool = true;
        try {
            scenario.robot.attach_tool(scenario.tool.tcp_from_flange, scenario.tool.spheres,
                                       scenario.tool.name);
        } catch (const Error& e) {
            reader.fail("tool", e.what(), tool);
        }
    }
    std::unique_ptr<InverseKinematics> ik;
    try {
        ik = std::make_unique<InverseKinematics>(robot);
    } catch (const Error& e) {
        reader.fail("robot.urdf", e.what());
    }

    // Start: joints, or a pose with its branch.
    const YAML::Node start = reader.required(root, "", "start");
    reader.expect_map(start, "start");
    reader.check_keys(start, "start", {"joints", "position", "orientation", "branch"});
    PoseEntry start_entry;
    start_entry.name = "start";
    start_entry.field = "start";
    if (const YAML::Node joints = start["joints"]) {
        if (start["position"] || start["orientation"]) {
            reader.fail("start", "give either joints or position/orientation, not both", start);
        }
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
        KinematicsData data(robot);
        forward_kinematics(robot, scenario.start_joints.data(), data);
        start_entry.pose = Pose::from_transform(data.flange);
        scenario.branch = ik->branch_of(scenario.start_joints.data());
        if (const YAML::Node branch = start["branch"]) {
            const IkBranch written = parse_branch(reader, branch, "start.branch");
            if (written != scenario.branch) {
                reader.fail("start.branch",
                            "'" + written.to_string() + "' is not the branch of start.joints ('" +
                                scenario.branch.to_string() + "')",
                            branch);
            }
        }
    } else {
        if (!start["position"] && !start["orientation"])
            reader.fail("start", "missing required field: joints, or position and orientation",
                        start);
        start_entry = parse_pose(reader, start, "start", "start");
        if (!start_entry.has_branch)
            reader.fail("start.branch", "missing required field (a start pose needs its branch)",
                        start);
        scenario.branch = start_entry.branch;
        const std::array<double, 6> zero{};
        if (!ik->solve_nearest(start_entry.pose.to_transform(), zero.data(),
                               scenario.start_joints.data(), &scenario.branch)) {
            reader.fail_plain("the start pose is unreachable on branch " +
                              scenario.branch.to_string() + " within the joint limits (" +
                              reachable_branches(*ik, start_entry.pose.to_transform()) + ")");
        }
    }

    // Vias and goal.
    std::vector<PoseEntry> entries{start_entry};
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
    const YAML::Node goal = reader.required(root, "", "goal");
    reader.expect_map(goal, "goal");
    reader.check_keys(goal, "goal", {"position", "orientation", "branch"});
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

    // Path layout.
    const YAML::Node path = reader.required(root, "", "path");
    reader.expect_map(path, "path");
    reader.check_keys(path, "path",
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
    const YAML::Node workspace = reader.required(path, "path", "workspace");
    reader.expect_map(workspace, "path.workspace");
    reader.check_keys(workspace, "path.workspace", {"min", "max"});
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

    // Cost weights and penalties.
    if (const YAML::Node weights = root["weights"]) {
        reader.expect_map(weights, "weights");
        reader.check_keys(
            weights, "weights",
            {"execution_time", "joint_distance", "cartesian_length", "singularity", "obstacle"});
        const std::pair<const char*, double*> fields[] = {
            {"execution_time", &scenario.weights.execution_time},
            {"joint_distance", &scenario.weights.joint_distance},
            {"cartesian_length", &scenario.weights.cartesian_length},
            {"singularity", &scenario.weights.singularity},
            {"obstacle", &scenario.weights.obstacle}};
        for (const auto& [key, target] : fields) {
            if (const YAML::Node value = weights[key])
                *target = reader.non_negative(value, join_path("weights", key));
        }
    }
    if (const YAML::Node penalties = root["penalties"]) {
        reader.expect_map(penalties, "penalties");
        reader.check_keys(penalties, "penalties",
                          {"manipulability_threshold", "clearance_margin", "unreachable",
                           "joint_limit", "collision"});
        const std::pair<const char*, double*> fields[] = {
            {"manipulability_threshold", &scenario.penalties.manipulability_threshold},
            {"clearance_margin", &scenario.penalties.clearance_margin},
            {"unreachable", &scenario.penalties.unreachable},
            {"joint_limit", &scenario.penalties.joint_limit},
            {"collision", &scenario.penalties.collision}};
        for (const auto& [key, target] : fields) {
            if (const YAML::Node value = penalties[key])
                *target = reader.non_negative(value, join_path("penalties", key));
        }
    }

    // Obstacles.
    if (const YAML::Node obstacles = root["obstacles"]) {
        if (!obstacles.IsNull()) {
            if (!obstacles.IsSequence())
                reader.fail("obstacles", "expected a list of obstacles", obstacles);
            std::set<std::string> names;
            for (std::size_t i = 0; i < obstacles.size(); ++i) {
                const std::string field = index_path("obstacles", i);
                Obstacle obstacle = parse_obstacle(reader, obstacles[i], field);
                if (!names.insert(obstacle.name).second) {
                    reader.fail(join_path(field, "name"),
                                "duplicate obstacle name '" + obstacle.name + "'",
                                obstacles[i]["name"]);
                }
                for (std::size_t k = 0; k < obstacle.allowed_links.size(); ++k) {
                    const std::string& link = obstacle.allowed_links[k];
                    std::vector<std::string> links = robot.link_names();
                    for (const CollisionSphere& sphere : robot.collision_spheres()) {
                        if (std::find(links.begin(), links.end(), sphere.link_name) == links.end())
                            links.push_back(sphere.link_name);
                    }
                    const bool known = std::find(links.begin(), links.end(), link) != links.end();
                    if (!known) {
                        std::string list;
                        for (const std::string& l : links)
                            list += (list.empty() ? "" : ", ") + l;
                        reader.fail(
                            index_path(join_path(field, "allowed_contacts"), k),
                            "'" + link + "' is not a link of the robot (links: " + list + ")",
                            obstacles[i]["allowed_contacts"]);
                    }
                }
                scenario.obstacles.push_back(std::move(obstacle));
            }
        }
    }

    // The imposed poses on the start branch: on one branch the arm's shape at a pose is unique (2pi
    // equivalents move no link), so an unreachable or colliding imposed pose dooms every path.
    const double margin = scenario.penalties.clearance_margin;
    check_clear(reader, robot, scenario.obstacles, scenario.start_joints.data(),
                "start configuration", margin, scenario.warnings);
    for (std::size_t i = 1; i < scenario.imposed.size(); ++i) {
        const ImposedPose& imposed = scenario.imposed[i];
        const std::string what =
            imposed.name == "goal" ? std::string("the goal") : "via '" + imposed.name + "'";
        const Transform target = imposed.pose.to_transform();
        std::array<double, 6> q{};
        if (!ik->solve_nearest(target, scenario.start_joints.data(), q.data(), &scenario.branch)) {
            reader.fail_plain(what + " is unreachable on branch " + scenario.branch.to_string() +
                              " within the joint limits (" + reachable_branches(*ik, target) + ")");
        }
        check_clear(reader, robot, scenario.obstacles, q.data(),
                    (imposed.name == "goal" ? std::string("goal") : "via '" + imposed.name + "'") +
                        " configuration",
                    margin, scenario.warnings);
    }
    return scenario;
}

}  // namespace trajswarm
