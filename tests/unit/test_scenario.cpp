// Scenario loading: the three shipped scenarios against the numbers written in their files (start
// pose against the independent DH model), one test per kind of loader error (asserting that the
// message names the field or the pose), building from sources without the disk, and the planning
// content: the default initial guess collides with the obstacles while a hand-made detour over
// them is reachable and collision-free at every sample.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "test_support.hpp"
#include "trajswarm/collision/obstacle.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/path/nurbs.hpp"
#include "trajswarm/path/path_model.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/robot/inverse_kinematics.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace {

using Eigen::Vector3d;
using trajswarm::Error;
using trajswarm::IkBranch;
using trajswarm::ImposedPose;
using trajswarm::InverseKinematics;
using trajswarm::KinematicsData;
using trajswarm::Obstacle;
using trajswarm::ObstacleShape;
using trajswarm::PathModel;
using trajswarm::Scenario;
using trajswarm::ScenarioSources;
using trajswarm::test::deploy_path;

// The values written in deploy/scenarios/*.yaml, repeated here as the reference.
const std::array<double, 6> kStartJoints = {-0.66, -0.65, 0.35, 0.0, 0.30, 0.66};
const Vector3d kViaPosition(1.2, 0.0, 0.7);
const Vector3d kGoalPosition(0.9, 0.7, 0.4);
// Tool pointing down: rotation of pi about the base x axis, (w, x, y, z) = (0, 1, 0, 0).
const Eigen::Matrix3d kToolDown = Eigen::Vector3d(1, -1, -1).asDiagonal();

std::string scenario_path(const std::string& name) {
    return deploy_path("scenarios/" + name + ".yaml");
}

ScenarioSources shipped_sources(const std::string& name) {
    return trajswarm::read_scenario_sources(scenario_path(name));
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// Replaces the single occurrence of `from`; a missing or repeated `from` fails the test.
std::string edit(const std::string& text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "text to replace not found: " << from;
    if (at == std::string::npos)
        return text;
    EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "text to replace repeated: " << from;
    std::string out = text;
    out.replace(at, from.size(), to);
    return out;
}

ScenarioSources edited(const std::string& name, const std::string& from, const std::string& to) {
    ScenarioSources sources = shipped_sources(name);
    sources.yaml = edit(sources.yaml, from, to);
    return sources;
}

// Builds and returns the error message ("" and a failure if nothing was thrown).
std::string build_error(const ScenarioSources& sources) {
    try {
        trajswarm::build_scenario(sources);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "build_scenario accepted the document:\n" << sources.yaml;
    return "";
}

void expect_error(const ScenarioSources& sources, const std::vector<std::string>& parts) {
    const std::string message = build_error(sources);
    for (const std::string& part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

std::string format(double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    return buffer;
}

// The tool path of x sampled as the cost samples it: uniform curve parameter, IK on the start
// branch nearest the previous sample, the robot's collision spheres against every obstacle.
struct Sweep {
    int unreachable = 0;
    double min_manipulability = std::numeric_limits<double>::infinity();
    std::vector<double> min_distance;  // per obstacle (m, negative: penetration)
    std::vector<double> deepest_u;     // curve parameter of that minimum
};

Sweep sweep(const Scenario& scenario, const Eigen::VectorXd& x) {
    const PathModel path(scenario.path);
    trajswarm::NurbsCurve curve = path.make_curve();
    path.build(x, curve);
    const InverseKinematics ik(scenario.robot);
    KinematicsData data(scenario.robot);
    const auto& spheres = scenario.robot.collision_spheres();

    Sweep result;
    result.min_distance.assign(scenario.obstacles.size(), std::numeric_limits<double>::infinity());
    result.deepest_u.assign(scenario.obstacles.size(), -1.0);
    std::array<double, 6> q = scenario.start_joints;
    for (int k = 0; k < scenario.samples; ++k) {
        const double u = static_cast<double>(k) / (scenario.samples - 1);
        trajswarm::Pose pose;
        pose.position = curve.point(u);
        pose.orientation = path.orientation_at(u);
        std::array<double, 6> next{};
        if (!ik.solve_nearest(pose.to_transform(), q.data(), next.data(), &scenario.branch)) {
            ++result.unreachable;
            continue;
        }
        q = next;
        trajswarm::forward_kinematics(scenario.robot, q.data(), data);
        trajswarm::compute_jacobian(scenario.robot, data);
        result.min_manipulability =
            std::min(result.min_manipulability, trajswarm::manipulability(data));
        for (std::size_t o = 0; o < scenario.obstacles.size(); ++o) {
            for (std::size_t s = 0; s < spheres.size(); ++s) {
                const Vector3d centre =
                    trajswarm::collision_sphere_centre(scenario.robot, data, static_cast<int>(s));
                const double d =
                    trajswarm::signed_distance(scenario.obstacles[o], centre, spheres[s].radius);
                if (d < result.min_distance[o]) {
                    result.min_distance[o] = d;
                    result.deepest_u[o] = u;
                }
            }
        }
    }
    return result;
}

// The default initial guess with every free control point raised to at least `height`: a detour
// over the obstacles (the via constraint pulls the curve back down through the via).
Eigen::VectorXd lifted_guess(const Scenario& scenario, double height) {
    const PathModel path(scenario.path);
    Eigen::VectorXd x = path.initial_guess();
    const int n_free = static_cast<int>(path.free_indices().size());
    for (int k = 0; k < n_free; ++k)
        x[3 * k + 2] = std::max(x[3 * k + 2], height);
    return x;
}

// ---------------------------------------------------------------------------------------------
// The shipped scenarios.

TEST(ShippedScenarios, HoldTheValuesWrittenInTheFiles) {
    const std::vector<std::string> names = {"free", "one_obstacle", "two_obstacles"};
    const std::vector<std::size_t> obstacle_counts = {0, 1, 2};
    for (std::size_t n = 0; n < names.size(); ++n) {
        SCOPED_TRACE(names[n]);
        const Scenario s = trajswarm::load_scenario(scenario_path(names[n]));
        EXPECT_EQ(s.name, names[n]);
        EXPECT_FALSE(s.description.empty());
        EXPECT_EQ(s.base_link, "base_link");
        EXPECT_EQ(s.tip_link, "tool0");
        EXPECT_EQ(s.robot.dof(), 6);
        EXPECT_EQ(s.robot.name(), "kuka_kr15");
        const std::vector<double> accelerations = {5.5, 5.5, 5.5, 14.0, 14.0, 27.0};
        EXPECT_EQ(s.sources.acceleration_limits, accelerations);
        for (int j = 0; j < 6; ++j)
            EXPECT_EQ(s.robot.limits()[j].acceleration, accelerations[j]);

        ASSERT_EQ(s.imposed.size(), 3u);
        EXPECT_EQ(s.imposed[0].name, "start");
        EXPECT_EQ(s.imposed[1].name, "transfer");
        EXPECT_EQ(s.imposed[2].name, "goal");
        EXPECT_EQ(s.branch.to_string(), "front-up-noflip");
        for (int j = 0; j < 6; ++j)
            EXPECT_EQ(s.start_joints[j], kStartJoints[j]);

        // Start pose = FK(start joints), checked with the DH table written independently of the
        // URDF; q5 = -(q2 + q3) with q4 = 0 points the tool straight down.
        const trajswarm::Transform dh = trajswarm::test::kr15_dh_flange(kStartJoints.data());
        EXPECT_LT((s.imposed[0].pose.position - dh.translation).norm(), 1e-12);
        EXPECT_LT(trajswarm::rotation_angle_between(
                      s.imposed[0].pose.orientation.toRotationMatrix(), dh.rotation),
                  1e-12);
        EXPECT_LT(trajswarm::rotation_angle_between(dh.rotation, kToolDown), 1e-12);
        EXPECT_LT((s.imposed[1].pose.position - kViaPosition).norm(), 1e-15);
        EXPECT_LT((s.imposed[2].pose.position - kGoalPosition).norm(), 1e-15);
        for (int i = 1; i < 3; ++i) {
            EXPECT_LT(trajswarm::rotation_angle_between(
                          s.imposed[i].pose.orientation.toRotationMatrix(), kToolDown),
                      1e-15);
        }
        ASSERT_EQ(s.path.imposed.size(), 3u);
        for (int i = 0; i < 3; ++i)
            EXPECT_EQ(s.path.imposed[i].position, s.imposed[i].pose.position);

        EXPECT_EQ(s.path.degree, 3);
        EXPECT_EQ(s.path.free_control_points, 8);
        EXPECT_EQ(s.samples, 64);
        EXPECT_EQ(s.path.workspace_min, Vector3d(0.4, -1.0, 0.1));
        EXPECT_EQ(s.path.workspace_max, Vector3d(1.5, 1.0, 1.3));
        EXPECT_EQ(s.path.weight_min, 0.5);
        EXPECT_EQ(s.path.weight_max, 2.0);
        EXPECT_EQ(PathModel(s.path).dimension(), 33);
        EXPECT_EQ(s.weights.execution_time, 1.0);
        EXPECT_EQ(s.weights.joint_distance, 0.05);
        EXPECT_EQ(s.weights.cartesian_length, 0.2);
        EXPECT_EQ(s.weights.singularity, 1.0);
        EXPECT_EQ(s.weights.obstacle, 10.0);
        EXPECT_EQ(s.penalties.manipulability_threshold, 0.01);
        EXPECT_EQ(s.penalties.clearance_margin, 0.05);
        EXPECT_EQ(s.penalties.unreachable, 100.0);
        EXPECT_EQ(s.penalties.joint_limit, 100.0);
        EXPECT_EQ(s.penalties.collision, 100.0);

        ASSERT_EQ(s.obstacles.size(), obstacle_counts[n]);
        if (s.obstacles.size() >= 1) {
            const Obstacle& pillar = s.obstacles[0];
            EXPECT_EQ(pillar.name, "pillar");
            EXPECT_EQ(pillar.shape, ObstacleShape::Cylinder);
            EXPECT_EQ(pillar.radius, 0.10);
            EXPECT_EQ(pillar.length, 0.65);
            EXPECT_EQ(pillar.pose.translation, Vector3d(1.05, -0.35, 0.325));
            EXPECT_TRUE(pillar.pose.rotation.isIdentity(0.0));
        }
        if (s.obstacles.size() >= 2) {
            const Obstacle& crate = s.obstacles[1];
            EXPECT_EQ(crate.name, "crate");
            EXPECT_EQ(crate.shape, ObstacleShape::Box);
            EXPECT_LT((crate.half_extents - Vector3d(0.125, 0.125, 0.325)).norm(), 1e-15);
            EXPECT_EQ(crate.pose.translation, Vector3d(1.05, 0.35, 0.325));
            const Eigen::Matrix3d yaw =
                Eigen::AngleAxisd(0.3, Vector3d::UnitZ()).toRotationMatrix();
            EXPECT_LT((crate.pose.rotation - yaw).norm(), 1e-14);
        }
    }
}

TEST(ShippedScenarios, ImposedPosesAreReachableAndWellConditioned) {
    const Scenario s = trajswarm::load_scenario(scenario_path("free"));
    const InverseKinematics ik(s.robot);
    KinematicsData data(s.robot);
    for (const ImposedPose& imposed : s.imposed) {
        SCOPED_TRACE(imposed.name);
        std::array<double, 6> q{};
        ASSERT_TRUE(ik.solve_nearest(imposed.pose.to_transform(), s.start_joints.data(), q.data(),
                                     &s.branch));
        const trajswarm::Transform dh = trajswarm::test::kr15_dh_flange(q.data());
        EXPECT_LT((dh.translation - imposed.pose.position).norm(), 1e-9);
        trajswarm::forward_kinematics(s.robot, q.data(), data);
        trajswarm::compute_jacobian(s.robot, data);
        EXPECT_GT(trajswarm::manipulability(data), 0.1);
        EXPECT_GT(std::abs(q[4]), 0.25);  // away from the wrist singularity q5 = 0
    }
}

TEST(ShippedScenarios, StartAsPoseWithBranchGivesTheSameConfiguration) {
    const Scenario reference = trajswarm::load_scenario(scenario_path("free"));
    const Vector3d p = reference.imposed[0].pose.position;
    const std::string start_pose = "start:\n  position: [" + format(p.x()) + ", " + format(p.y()) +
                                   ", " + format(p.z()) +
                                   "]\n  orientation: [0, 1, 0, 0]\n  branch: front-up-noflip\n";
    ScenarioSources sources = shipped_sources("free");
    const std::size_t begin = sources.yaml.find("start:\n");
    const std::size_t end = sources.yaml.find("vias:\n");
    ASSERT_NE(begin, std::string::npos);
    ASSERT_NE(end, std::string::npos);
    sources.yaml.replace(begin, end - begin, start_pose);
    const Scenario s = trajswarm::build_scenario(sources);
    EXPECT_EQ(s.branch.to_string(), "front-up-noflip");
    for (int j = 0; j < 6; ++j)
        EXPECT_NEAR(s.start_joints[j], kStartJoints[j], 1e-9) << "joint " << j;
    const trajswarm::Transform dh = trajswarm::test::kr15_dh_flange(s.start_joints.data());
    EXPECT_LT((dh.translation - p).norm(), 1e-12);
    EXPECT_LT(trajswarm::rotation_angle_between(dh.rotation, kToolDown), 1e-12);

    // The same pose on the flip branch: the other wrist solution, q4 and q6 turned by pi.
    ScenarioSources flip = sources;
    for (std::size_t at; (at = flip.yaml.find("front-up-noflip")) != std::string::npos;)
        flip.yaml.replace(at, std::string("front-up-noflip").size(), "front-up-flip");
    const Scenario f = trajswarm::build_scenario(flip);
    EXPECT_EQ(f.branch.to_string(), "front-up-flip");
    EXPECT_NEAR(f.start_joints[4], -kStartJoints[4], 1e-9);
    EXPECT_NEAR(std::abs(f.start_joints[3]), M_PI, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Loader errors: one test per kind; each message names the scenario, the field or the pose.

TEST(ScenarioErrors, UnknownKeyIsNamedWithWhereItIsAndTheKnownKeys) {
    expect_error(
        edited("free", "  samples: 64", "  sample: 64"),
        {"scenario '", "free.yaml", "unknown key 'sample' in path", "did you mean 'samples'?",
         "known keys: degree, free_control_points, samples", "(line "});
    expect_error(edited("free", "name: free\n", "name: free\ncolour: red\n"),
                 {"unknown key 'colour' at the top level", "known keys: name, description"});
    expect_error(
        edited("one_obstacle", "    radius: 0.10\n", "    radius: 0.10\n    size: [1, 1, 1]\n"),
        {"unknown key 'size' in obstacles[0] (a cylinder)", "radius, length"});
    expect_error(
        edited("free", "  branch: front-up-noflip\n", "  branch: front-up-noflip\n  name: g\n"),
        {"unknown key 'name' in goal"});
}

TEST(ScenarioErrors, MissingFieldIsNamed) {
    expect_error(edited("free", "goal:\n  position: [0.9, 0.7, 0.4]\n", "goal:\n"),
                 {"goal.position: missing required field"});
    expect_error(edited("free", "  free_control_points: 8", "  #"),
                 {"path.free_control_points: missing required field"});
    expect_error(edited("one_obstacle", "    length: 0.65\n", ""),
                 {"obstacles[0].length: missing required field"});
    expect_error(edited("free", "  - name: transfer\n", "  - \n"), {"vias[0].name: missing"});
    ScenarioSources no_name = shipped_sources("free");
    no_name.yaml = edit(no_name.yaml, "name: free\n", "");
    expect_error(no_name, {"name: missing required field"});
}

TEST(ScenarioErrors, NaNIsRejectedInEveryForm) {
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.9, 0.7, .nan]"),
                 {"goal.position[2]: NaN or infinity is not allowed", "'.nan'"});
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.9, nan, 0.4]"),
                 {"goal.position[1]: NaN or infinity is not allowed", "'nan'"});
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[\"NaN\", 0.7, 0.4]"),
                 {"goal.position[0]: expected a number, got the quoted text 'NaN'"});
    expect_error(edited("free", "  execution_time: 1.0", "  execution_time: .NaN"),
                 {"weights.execution_time: NaN"});
    expect_error(edited("free", "[-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
                        "[-0.66, -0.65, 0.35, 0.0, -nan, 0.66]"),
                 {"start.joints[4]: NaN"});
}

TEST(ScenarioErrors, InfinityIsRejectedInEveryForm) {
    expect_error(edited("free", "[1.2, 0.0, 0.7]", "[.inf, 0.0, 0.7]"),
                 {"vias[0].position[0]: NaN or infinity is not allowed"});
    expect_error(edited("one_obstacle", "    radius: 0.10", "    radius: -.inf"),
                 {"obstacles[0].radius: NaN or infinity"});
    expect_error(edited("one_obstacle", "    radius: 0.10", "    radius: inf"),
                 {"obstacles[0].radius: NaN or infinity"});
    expect_error(edited("free", "  clearance_margin: 0.05", "  clearance_margin: 1e400"),
                 {"penalties.clearance_margin: number '1e400' is out of range"});
    expect_error(edited("free", "max: [1.5, 1.0, 1.3]", "max: [1.5, +Infinity, 1.3]"),
                 {"path.workspace.max[1]: NaN or infinity"});
}

TEST(ScenarioErrors, ZeroNormQuaternionIsNamed) {
    expect_error(edited("free", "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]",
                        "  position: [0.9, 0.7, 0.4]\n  orientation: [0, 0, 0, 0]"),
                 {"free.yaml': goal.orientation: zero-norm quaternion"});
    expect_error(edited("two_obstacles", "[0.9887710779360422, 0.0, 0.0, 0.14943813247359922]",
                        "[0, 0, 0, 1e-12]"),
                 {"obstacles[1].orientation: zero-norm quaternion"});
}

TEST(ScenarioErrors, UnnormalisedQuaternionIsNormalised) {
    const Scenario s = trajswarm::build_scenario(
        edited("free", "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]",
               "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 3.0, 0.0, 0.0]"));
    EXPECT_NEAR(s.imposed[2].pose.orientation.norm(), 1.0, 1e-15);
    EXPECT_NEAR(s.path.imposed[2].orientation.norm(), 1.0, 1e-15);
    EXPECT_EQ(s.imposed[2].pose.orientation.x(), 1.0);
}

TEST(ScenarioErrors, UnreachableImposedPoseIsNamed) {
    // 2.5 m from the base axis: beyond the arm's ~1.9 m reach on every branch.
    expect_error(edited("free", "[1.2, 0.0, 0.7]", "[2.5, 0.0, 0.7]"),
                 {"via 'transfer' is unreachable on branch front-up-noflip within the joint "
                  "limits",
                  "no branch reaches it"});
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.0, 0.0, 3.0]"),
                 {"the goal is unreachable on branch front-up-noflip"});
    // Close to the base axis the front shoulder cannot fold back enough; the back shoulder can.
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.3, 0.0, 0.5]"),
                 {"the goal is unreachable on branch front-up-noflip within the joint limits "
                  "(reachable on: back-up-noflip, back-up-flip)"});
    // A start pose out of reach.
    ScenarioSources start_pose = shipped_sources("free");
    start_pose.yaml = edit(
        start_pose.yaml, "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n",
        "  position: [3.0, 0.0, 0.5]\n  orientation: [1, 0, 0, 0]\n  branch: front-up-noflip\n");
    expect_error(start_pose, {"the start pose is unreachable on branch front-up-noflip"});
}

TEST(ScenarioErrors, BranchMismatchAlongThePathIsNamed) {
    expect_error(edited("free", "  branch: front-up-noflip", "  branch: front-up-flip"),
                 {"goal.branch: 'front-up-flip' differs from the start configuration's branch "
                  "'front-up-noflip'"});
    expect_error(
        edited("free", "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n",
               "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n  branch: back-up-noflip\n"),
        {"start.branch: 'back-up-noflip' is not the branch of start.joints "
         "('front-up-noflip')"});
}

TEST(ScenarioErrors, ObstacleIntersectingTheRobotAtTheStartIsNamed) {
    // A 2 cm ball 5 cm below the tool point (the tool points down): inside the tool sphere
    // (r 0.062) but clear of the flange sphere above it (0.12 - 0.095 - 0.02 > 0).
    const Scenario free = trajswarm::load_scenario(scenario_path("free"));
    const Vector3d p = free.imposed[0].pose.position - Vector3d(0, 0, 0.05);
    const std::string ball = "obstacles:\n  - name: blocker\n    shape: sphere\n    position: [" +
                             format(p.x()) + ", " + format(p.y()) + ", " + format(p.z()) +
                             "]\n    radius: 0.02\n";
    expect_error(edited("free", "obstacles: []\n", ball),
                 {"obstacle 'blocker' intersects the robot's link 'tool0' at the start "
                  "configuration",
                  "penetration 0.032 m"});
    // Around the base: the base link's sphere.
    expect_error(
        edited("free", "obstacles: []\n",
               "obstacles:\n  - {name: plinth, shape: box, position: [0.3, 0, 0.1], size: [0.2, "
               "0.2, 0.2]}\n"),
        {"obstacle 'plinth' intersects the robot's link 'base_link' at the start configuration"});
}

TEST(ScenarioErrors, ObstacleIntersectingTheRobotAtAViaIsNamed) {
    const Vector3d p = kViaPosition - Vector3d(0, 0, 0.05);
    const std::string ball = "obstacles:\n  - name: blocker\n    shape: sphere\n    position: [" +
                             format(p.x()) + ", " + format(p.y()) + ", " + format(p.z()) +
                             "]\n    radius: 0.02\n";
    expect_error(edited("free", "obstacles: []\n", ball),
                 {"obstacle 'blocker' intersects the robot's link 'tool0' at the via 'transfer' "
                  "configuration"});
}

TEST(ScenarioErrors, WrongVectorLengthIsNamed) {
    expect_error(edited("free", "[1.2, 0.0, 0.7]", "[1.2, 0.0]"),
                 {"vias[0].position: expected a list of 3 numbers (x, y, z in metres), got 2 "
                  "value(s)"});
    expect_error(edited("free", "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]",
                        "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0]"),
                 {"goal.orientation: expected a list of 4 numbers (w, x, y, z), got 3"});
    expect_error(
        edited("free", "[-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]", "[-0.66, -0.65, 0.35, 0.0, 0.30]"),
        {"start.joints: expected a list of 6 numbers (radians), got 5"});
    expect_error(edited("two_obstacles", "size: [0.25, 0.25, 0.65]", "size: 0.25"),
                 {"obstacles[1].size: expected a list of 3 numbers", "got no list"});
}

TEST(ScenarioErrors, UnknownShapeIsNamed) {
    expect_error(edited("one_obstacle", "shape: cylinder", "shape: cone"),
                 {"obstacles[0].shape: unknown obstacle shape 'cone' (known: sphere, box, "
                  "cylinder, plane)"});
}

TEST(ScenarioErrors, UnknownBranchIsNamed) {
    expect_error(edited("free", "  branch: front-up-noflip", "  branch: front-sideways"),
                 {"goal.branch: unknown IK branch 'front-sideways'"});
}

TEST(ScenarioErrors, BadUrdfReportsTheRobotModelsMessage) {
    ScenarioSources broken = shipped_sources("free");
    broken.urdf_xml = "<robot name='r'><link name='base_link'></robot>";
    expect_error(broken, {"free.yaml': robot.urdf: URDF: malformed document"});

    expect_error(edited("free", "  tip_link: tool0", "  tip_link: flange"),
                 {"robot.urdf: URDF: tip link 'flange' not found"});

    ScenarioSources empty = shipped_sources("free");
    empty.urdf_xml.clear();
    expect_error(empty, {"robot.urdf: the sources carry no URDF content"});

    ScenarioSources five = shipped_sources("free");
    five.acceleration_limits = {1, 2, 3, 4, 5};
    expect_error(five, {"robot.limits: acceleration limits: expected 6 values, got 5"});
}

TEST(ScenarioErrors, OtherValueChecksNameTheirField) {
    struct Case {
        std::string file, from, to;
        std::vector<std::string> parts;
    };
    const std::vector<Case> cases = {
        {"free",
         "  samples: 64",
         "  samples: 1",
         {"path.samples: 1 is out of range (allowed 2..100000)"}},
        {"free", "  samples: 64", "  samples: 100001", {"path.samples: 100001 is out of range"}},
        {"free", "  samples: 64", "  samples: 64.5", {"path.samples: expected a whole number"}},
        {"free", "  degree: 3", "  degree: 8", {"path.degree: 8 is out of range (allowed 2..7)"}},
        {"free", "  degree: 3", "  degree: 1", {"path.degree: 1 is out of range"}},
        {"free",
         "  free_control_points: 8",
         "  free_control_points: 1",
         {"path: path with 1 via pose(s) and degree 3 needs at least 2 free control points, got "
          "1"}},
        {"free",
         "min: [0.4, -1.0, 0.1]",
         "min: [0.4, -1.0, 1.4]",
         {"path.workspace: min exceeds max on z (1.4 > 1.3)"}},
        {"free",
         "weight_range: [0.5, 2.0]",
         "weight_range: [2.0, 0.5]",
         {"path.weight_range: need 0 < min <= max"}},
        {"two_obstacles",
         "size: [0.25, 0.25, 0.65]",
         "size: [0.25, -0.25, 0.65]",
         {"obstacles[1].size[1]: must be positive, got -0.25"}},
        {"one_obstacle", "radius: 0.10", "radius: 0", {"obstacles[0].radius: must be positive"}},
        {"two_obstacles",
         "  - name: crate",
         "  - name: pillar",
         {"obstacles[1].name: duplicate obstacle name 'pillar'"}},
        {"free",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
         "  joints: [-0.66, -0.65, 1.5, 0.0, 0.30, 0.66]",
         {"start.joints[2]: 1.5 rad is outside the limits [-3.83972, 1.11701] of joint "
          "'joint_3'"}},
        {"free",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n  position: [1, 0, 1]",
         {"start: give either joints or position/orientation, not both"}},
        {"free",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
         "  position: [0.9, -0.7, 0.4]\n  orientation: [0, 1, 0, 0]",
         {"start.branch: missing required field"}},
        {"free",
         "  execution_time: 1.0",
         "  execution_time: -1.0",
         {"weights.execution_time: must not be negative, got -1"}},
        {"free",
         "  collision: 100.0",
         "  collision: \"100\"",
         {"penalties.collision: expected a number, got the quoted text '100'"}},
        {"free",
         "  collision: 100.0",
         "  collision: lots",
         {"penalties.collision: expected a number, got 'lots'"}},
        {"free",
         "  collision: 100.0",
         "  collision: [1]",
         {"penalties.collision: expected a number"}},
        {"free",
         "  collision: 100.0",
         "  collision: 100.0\n  collision: 50.0",
         {"penalties: duplicate key 'collision'"}},
        {"free",
         "vias:\n  - name: transfer\n    position: [1.2, 0.0, 0.7]\n    orientation: [0.0, 1.0, "
         "0.0, 0.0]\n",
         "vias: {transfer: 1}\n",
         {"vias: expected a list of via poses (or [] for a direct move)"}},
        {"free", "  - name: transfer\n", "  - name: goal\n", {"vias[0].name: 'goal' is reserved"}},
        {"free", "obstacles: []", "obstacles: {pillar: 1}", {"obstacles: expected a list"}},
        {"free",
         "goal:\n  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]\n  branch: "
         "front-up-noflip\n",
         "goal: [1, 2]\n",
         {"goal: expected a mapping"}},
        {"free", "path:\n  degree", "path:\n  [degree", {"YAML syntax error"}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.to);
        expect_error(edited(c.file, c.from, c.to), c.parts);
    }

    // Two vias with one name.
    ScenarioSources twice = shipped_sources("free");
    const std::string via =
        "  - name: transfer\n    position: [1.2, 0.0, 0.7]\n    orientation: [0.0, 1.0, 0.0, "
        "0.0]\n";
    twice.yaml = edit(twice.yaml, via, via + via);
    expect_error(twice, {"vias[1].name: duplicate via name 'transfer'"});
}

// `algorithm:` is kept as written (the planner checks the engine name: test_planner.cpp).
TEST(ScenarioAlgorithm, IsReadAsWrittenAndMustBeANonEmptyText) {
    EXPECT_EQ(trajswarm::build_scenario(shipped_sources("free")).algorithm, "");
    const Scenario named =
        trajswarm::build_scenario(edited("free", "name: free\n", "name: free\nalgorithm: cmaes\n"));
    EXPECT_EQ(named.algorithm, "cmaes");
    expect_error(edited("free", "name: free\n", "name: free\nalgorithm: \"\"\n"),
                 {"algorithm: must not be empty"});
    expect_error(edited("free", "name: free\n", "name: free\nalgorithm: [pso]\n"),
                 {"algorithm: expected a text value"});
}

TEST(ScenarioErrors, ReadingReportsMissingFiles) {
    try {
        trajswarm::read_scenario_sources(scenario_path("no_such_scenario"));
        ADD_FAILURE() << "no error for a missing file";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no_such_scenario.yaml': cannot open the file"),
                  std::string::npos)
            << e.what();
    }
    // A copy whose robot file path points nowhere.
    const std::string path = "/tmp/trajswarm_test_scenario_" + std::to_string(getpid()) + ".yaml";
    {
        std::ofstream out(path);
        out << edit(read_file(scenario_path("free")), "../robots/kr15/kr15.urdf", "missing.urdf");
    }
    try {
        trajswarm::read_scenario_sources(path);
        ADD_FAILURE() << "no error for a missing URDF";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("robot.urdf: cannot open '/tmp/missing.urdf'"),
                  std::string::npos)
            << e.what();
    }
    std::remove(path.c_str());
}

// ---------------------------------------------------------------------------------------------
// Sources: read once, built anywhere.

void expect_same(const Scenario& a, const Scenario& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.description, b.description);
    EXPECT_EQ(a.branch, b.branch);
    EXPECT_EQ(a.start_joints, b.start_joints);
    EXPECT_EQ(a.samples, b.samples);
    ASSERT_EQ(a.imposed.size(), b.imposed.size());
    for (std::size_t i = 0; i < a.imposed.size(); ++i) {
        EXPECT_EQ(a.imposed[i].name, b.imposed[i].name);
        EXPECT_EQ(a.imposed[i].pose.position, b.imposed[i].pose.position);
        EXPECT_EQ(a.imposed[i].pose.orientation.coeffs(), b.imposed[i].pose.orientation.coeffs());
    }
    EXPECT_EQ(a.path.workspace_min, b.path.workspace_min);
    EXPECT_EQ(a.path.workspace_max, b.path.workspace_max);
    EXPECT_EQ(a.path.free_control_points, b.path.free_control_points);
    EXPECT_EQ(PathModel(a.path).initial_guess(), PathModel(b.path).initial_guess());
    ASSERT_EQ(a.robot.dof(), b.robot.dof());
    for (int j = 0; j < a.robot.dof(); ++j) {
        EXPECT_EQ(a.robot.limits()[j].lower, b.robot.limits()[j].lower);
        EXPECT_EQ(a.robot.limits()[j].upper, b.robot.limits()[j].upper);
        EXPECT_EQ(a.robot.limits()[j].velocity, b.robot.limits()[j].velocity);
        EXPECT_EQ(a.robot.limits()[j].acceleration, b.robot.limits()[j].acceleration);
    }
    EXPECT_EQ(a.robot.collision_spheres().size(), b.robot.collision_spheres().size());
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    for (std::size_t o = 0; o < a.obstacles.size(); ++o) {
        EXPECT_EQ(a.obstacles[o].name, b.obstacles[o].name);
        EXPECT_EQ(a.obstacles[o].pose.translation, b.obstacles[o].pose.translation);
        EXPECT_EQ(a.obstacles[o].pose.rotation, b.obstacles[o].pose.rotation);
        EXPECT_EQ(a.obstacles[o].half_extents, b.obstacles[o].half_extents);
        EXPECT_EQ(a.obstacles[o].radius, b.obstacles[o].radius);
        EXPECT_EQ(a.obstacles[o].length, b.obstacles[o].length);
    }
}

TEST(ScenarioSourcesTest, ReadResolvesTheRobotFilesBesideTheScenario) {
    const ScenarioSources sources = shipped_sources("two_obstacles");
    EXPECT_EQ(sources.label, scenario_path("two_obstacles"));
    EXPECT_EQ(sources.yaml, read_file(scenario_path("two_obstacles")));
    EXPECT_EQ(sources.urdf_xml, read_file(deploy_path("robots/kr15/kr15.urdf")));
    EXPECT_EQ(sources.acceleration_limits, std::vector<double>({5.5, 5.5, 5.5, 14.0, 14.0, 27.0}));

    // A relative scenario path resolves from the working directory, the robot files from the
    // scenario's folder.
    char previous[4096];
    ASSERT_NE(getcwd(previous, sizeof previous), nullptr);
    ASSERT_EQ(chdir(TRAJSWARM_DEPLOY_DIR), 0);
    const ScenarioSources relative =
        trajswarm::read_scenario_sources("scenarios/two_obstacles.yaml");
    ASSERT_EQ(chdir(previous), 0);
    EXPECT_EQ(relative.label, "scenarios/two_obstacles.yaml");
    EXPECT_EQ(relative.urdf_xml, sources.urdf_xml);
    EXPECT_EQ(relative.acceleration_limits, sources.acceleration_limits);
}

TEST(ScenarioSourcesTest, BuildUsesOnlyTheSources) {
    const Scenario from_file = trajswarm::load_scenario(scenario_path("two_obstacles"));

    // The robot paths in the document point nowhere, the label is not a path and the working
    // directory is elsewhere: building must not touch the disk.
    ScenarioSources request = shipped_sources("two_obstacles");
    request.label = "request 42";
    request.yaml = edit(request.yaml, "../robots/kr15/kr15.urdf", "/nonexistent/kr15.urdf");
    request.yaml = edit(request.yaml, "../robots/kr15/kr15_limits.yaml", "/nonexistent/l.yaml");
    char previous[4096];
    ASSERT_NE(getcwd(previous, sizeof previous), nullptr);
    ASSERT_EQ(chdir("/"), 0);
    const Scenario from_request = trajswarm::build_scenario(request);
    ScenarioSources bad = request;
    bad.yaml = edit(bad.yaml, "shape: cylinder", "shape: cone");
    const std::string message = build_error(bad);
    ASSERT_EQ(chdir(previous), 0);

    expect_same(from_file, from_request);
    EXPECT_EQ(from_request.sources.label, "request 42");
    EXPECT_EQ(from_request.sources.yaml, request.yaml);
    EXPECT_EQ(message.rfind("scenario 'request 42': obstacles[0].shape", 0), 0u) << message;

    // The acceleration limits come from the sources, not from the document's file.
    ScenarioSources custom = request;
    custom.acceleration_limits = {1, 2, 3, 4, 5, 6};
    const Scenario with_custom = trajswarm::build_scenario(custom);
    for (int j = 0; j < 6; ++j)
        EXPECT_EQ(with_custom.robot.limits()[j].acceleration, j + 1.0);
    ScenarioSources none = request;
    none.acceleration_limits.clear();
    const Scenario placeholder = trajswarm::build_scenario(none);
    for (int j = 0; j < 6; ++j) {
        EXPECT_EQ(
            placeholder.robot.limits()[j].acceleration,
            trajswarm::RobotModel::from_urdf_string(request.urdf_xml).limits()[j].acceleration);
    }
}

// ---------------------------------------------------------------------------------------------
// The planning content of the scenarios.

TEST(ScenarioPlanning, InitialGuessCollidesWithEveryObstacle) {
    const Scenario free = trajswarm::load_scenario(scenario_path("free"));
    const Sweep free_sweep = sweep(free, PathModel(free.path).initial_guess());
    EXPECT_EQ(free_sweep.unreachable, 0);
    EXPECT_GT(free_sweep.min_manipulability, 0.05);
    EXPECT_TRUE(free_sweep.min_distance.empty());

    // The same curve (same imposed poses and layout) against the obstacles.
    const Scenario one = trajswarm::load_scenario(scenario_path("one_obstacle"));
    const Sweep one_sweep = sweep(one, PathModel(one.path).initial_guess());
    EXPECT_EQ(one_sweep.unreachable, 0);
    ASSERT_EQ(one_sweep.min_distance.size(), 1u);
    EXPECT_LT(one_sweep.min_distance[0], -0.1);  // the pillar, on the start -> transfer half
    EXPECT_LT(one_sweep.deepest_u[0], 0.5);

    const Scenario two = trajswarm::load_scenario(scenario_path("two_obstacles"));
    const Sweep two_sweep = sweep(two, PathModel(two.path).initial_guess());
    EXPECT_EQ(two_sweep.unreachable, 0);
    ASSERT_EQ(two_sweep.min_distance.size(), 2u);
    EXPECT_EQ(two_sweep.min_distance[0], one_sweep.min_distance[0]);
    EXPECT_LT(two_sweep.min_distance[0], -0.1);
    EXPECT_LT(two_sweep.min_distance[1], -0.1);  // the crate, on the transfer -> goal half
    EXPECT_GT(two_sweep.deepest_u[1], 0.5);
    std::printf(
        "initial guess: deepest penetration pillar %.4f m (u = %.3f), crate %.4f m "
        "(u = %.3f)\n",
        -two_sweep.min_distance[0], two_sweep.deepest_u[0], -two_sweep.min_distance[1],
        two_sweep.deepest_u[1]);
}

TEST(ScenarioPlanning, DetourOverTheObstaclesIsFeasible) {
    for (const std::string name : {"one_obstacle", "two_obstacles"}) {
        SCOPED_TRACE(name);
        const Scenario s = trajswarm::load_scenario(scenario_path(name));
        const Eigen::VectorXd x = lifted_guess(s, 0.95);
        const PathModel path(s.path);
        ASSERT_TRUE((x.array() >= path.lower_bounds().array()).all());
        ASSERT_TRUE((x.array() <= path.upper_bounds().array()).all());
        const Sweep detour = sweep(s, x);
        EXPECT_EQ(detour.unreachable, 0);
        EXPECT_GT(detour.min_manipulability, 0.05);
        for (std::size_t o = 0; o < s.obstacles.size(); ++o) {
            SCOPED_TRACE(s.obstacles[o].name);
            // Clear by more than the cost's clearance margin: no penalty at all.
            EXPECT_GT(detour.min_distance[o], s.penalties.clearance_margin);
        }
        // The detour still passes exactly through the imposed positions.
        trajswarm::NurbsCurve curve = path.make_curve();
        path.build(x, curve);
        for (std::size_t i = 0; i < s.imposed.size(); ++i) {
            EXPECT_LT(
                (curve.point(path.imposed_parameters()[i]) - s.imposed[i].pose.position).norm(),
                1e-12);
        }
    }
}

}  // namespace
