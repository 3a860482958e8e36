#pragma once
// A planning scenario: the robot, the imposed poses, the path layout, the cost's weights and
// penalties, the obstacles. Built from "sources" (the YAML text plus the robot files' contents) so
// that the same validation runs in the CLI, in the coordinator and in workers, none of which needs
// the other's disk. See docs/cost.md and deploy/scenarios/*.yaml.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "trajswarm/collision/obstacle.hpp"
#include "trajswarm/path/path_model.hpp"
#include "trajswarm/robot/dynamics.hpp"
#include "trajswarm/robot/inverse_kinematics.hpp"
#include "trajswarm/robot/robot_model.hpp"

namespace trajswarm {

// Weights of the five criteria in the cost (units: per second, per radian, per metre, per unit of
// penalty). Defaults: see docs/cost.md.
struct CostWeights {
    double execution_time = 1.0;
    double joint_distance = 0.05;
    double cartesian_length = 0.2;
    double singularity = 1.0;
    double obstacle = 10.0;
};

// Shapes of the penalties and the hard-violation constants.
struct PenaltySettings {
    double manipulability_threshold = 0.01;  // penalty below this sqrt(det(J J^T)) (m^3)
    double clearance_margin = 0.05;          // obstacle penalty starts below this clearance (m)
    double unreachable = 100.0;              // added per unreachable sample
    double joint_limit = 100.0;              // added per sample whose IK exists only out of limits
    double collision = 100.0;                // added per colliding sample
};

// Everything read from outside, as text and numbers: what a DDS request carries.
struct ScenarioSources {
    std::string label;                        // for messages: a file path or a request id
    std::string yaml;                         // the scenario document
    std::string urdf_xml;                     // the robot description's content
    std::vector<double> acceleration_limits;  // empty: the model's placeholder (2 x velocity)
    // N m; empty: the URDF's efforts (0 = none). Carried over DDS like the acceleration limits
    // (PlanRequest/Problem torque_limits): a worker's cost of `enforce_torque_limits` needs them.
    std::vector<double> torque_limits = {};
    // The limits file those came from, for reports (result.json); empty when none was read (a
    // request's limits, or none at all).
    std::string limits_file = {};
};

struct ImposedPose {
    std::string name;  // "start", "goal", or the via's name
    Pose pose;
};

// A tool mounted on the flange: the tool centre point (TCP) and the tool's collision volume. With
// a tool, every pose in the scenario (start, vias, goal, the path) is the TCP's.
struct ToolSpec {
    std::string name = "tool";
    Transform tcp_from_flange;                                // the TCP frame in the flange frame
    std::vector<std::pair<Eigen::Vector3d, double>> spheres;  // centre in the flange frame, radius
    // What the tool (and what it carries) weighs, for the dynamics (torques, `trajswarm track`):
    // centre of mass and inertia (about the centre of mass) in the flange frame.
    Payload payload;
};

// The tool's payload expressed in the robot model's tip frame (the TCP once a tool is mounted),
// as DynamicsModel wants it; an empty payload without a tool.
Payload tip_payload(const struct Scenario& scenario);

struct Scenario {
    std::string name;
    std::string description;
    // `algorithm:`, the engine a plan uses when the request names none; empty: none. Checked
    // against the engines by the planner (choose_algorithm in planning/plan_defaults.hpp).
    std::string algorithm;
    ScenarioSources sources;  // kept so that a scenario can be sent as it was read
    RobotModel robot;
    std::string base_link = "base_link";
    std::string tip_link = "tool0";
    std::vector<ImposedPose> imposed;  // start, vias..., goal
    IkBranch branch;                   // the start configuration's branch, kept along the path
    std::array<double, 6> start_joints{};
    PathSpec path;  // built from `imposed` and the path section
    int samples = 64;
    CostWeights weights;
    PenaltySettings penalties;
    std::vector<Obstacle> obstacles;
    bool has_tool = false;
    ToolSpec tool;  // mounted on `robot` already when has_tool
    // `enforce_torque_limits: true`: the joint torques (with the tool's payload) are a feasibility
    // condition of the cost, the export's time scaling and the verdict (torque_time_scale.hpp).
    // Needs torque limits on every joint. Default false: torques are reported only.
    bool enforce_torque_limits = false;
    // Things that are legal but probably not what the user wants (an imposed pose inside an
    // obstacle's clearance margin...), one sentence each, naming the pose and the numbers.
    std::vector<std::string> warnings;
};

// Bounds enforced by build_scenario (see docs/scenarios.md): path.samples in [kMinScenarioSamples,
// kMaxScenarioSamples]; path.free_control_points at most kMaxScenarioFreeControlPoints.
constexpr int kMinScenarioSamples = 2;
constexpr int kMaxScenarioSamples = 100000;
constexpr int kMaxScenarioFreeControlPoints = 1000;

// The files of a robot model found by name: <dir>/<name>/<name>.urdf and, if present,
// <dir>/<name>/<name>_limits.yaml (empty otherwise).
struct RobotModelFiles {
    std::string urdf;
    std::string limits;
};

// The first directory of `search_path` that holds <name>/<name>.urdf. Throws Error listing the
// directories searched and the models they hold when none does, or when `name` is not a plain
// name (no '/').
RobotModelFiles find_robot_model(const std::string& name,
                                 const std::vector<std::string>& search_path);

// Reads a scenario file and the robot files it names: `robot.urdf` and `robot.limits` relative to
// the scenario's folder, or `robot.model` looked up in `robot_search_path` (find_robot_model; an
// explicit `robot.limits` wins over the model's). Throws Error naming the file and the problem.
// The core reads no environment: callers pass the search path (the CLI: TRAJSWARM_ROBOT_PATH,
// the installed and the source tree's robots).
ScenarioSources read_scenario_sources(const std::string& path,
                                      const std::vector<std::string>& robot_search_path = {});

// Parses and validates: unknown keys, missing fields, NaN/inf, zero-norm quaternions, imposed poses
// unreachable on the start branch (named), obstacles intersecting the robot at the start
// configuration (or at any imposed pose's configuration on that branch), bad robot. Throws Error
// naming the field or the pose. Reads nothing from disk: only `sources`.
Scenario build_scenario(const ScenarioSources& sources);

inline Scenario load_scenario(const std::string& path,
                              const std::vector<std::string>& robot_search_path = {}) {
    return build_scenario(read_scenario_sources(path, robot_search_path));
}

}  // namespace trajswarm
