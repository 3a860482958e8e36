#pragma once
// The sections of a scenario, each parsed on its own with the shared reader (internal to
// problem/): poses and IK branches, the tool, the robot, obstacles, and the clearance check of the
// robot at the imposed poses.
#include "scenario_reader.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm::scenario_detail {

// A pose as written in the document, before IK.
struct PoseEntry {
    std::string name;   // "start", "goal" or the via's name
    std::string field;  // "start", "goal", "vias[i]"
    Pose pose;
    bool has_branch = false;
    IkBranch branch;
    YAML::Node branch_node;
};

IkBranch parse_branch(const Reader& reader, const YAML::Node& node, const std::string& field);

PoseEntry parse_pose(const Reader& reader, const YAML::Node& node, const std::string& field,
                     std::string name);

// tool: {name, tcp: {position, orientation}, spheres: [{position, radius}, ...]}
ToolSpec parse_tool(const Reader& reader, const YAML::Node& node);

RobotModel build_robot(const Reader& reader, const ScenarioSources& sources,
                       const std::string& base_link, const std::string& tip_link);

// Branches on which the pose is reachable within the limits, for the unreachable message.
std::string reachable_branches(const InverseKinematics& ik, const Transform& target);

Obstacle parse_obstacle(const Reader& reader, const YAML::Node& node, const std::string& field);

// Fails on the first robot sphere that intersects an obstacle at configuration q (allowed
// contacts excepted); adds a warning, by name and number, for every pair inside the clearance
// margin (the optimiser cannot move an imposed pose away, so that penalty is there to stay).
void check_clear(const Reader& reader, const RobotModel& robot,
                 const std::vector<Obstacle>& obstacles, const double* q,
                 const std::string& configuration, double margin,
                 std::vector<std::string>& warnings);

}  // namespace trajswarm::scenario_detail
