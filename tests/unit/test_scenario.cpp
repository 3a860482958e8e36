// Scenario loading: the three shipped scenarios against the numbers written in their files (start
// pose against the independent DH model), building from sources without the disk, and the planning
// content: the default initial guess collides with the obstacles while a hand-made detour over
// them is reachable and collision-free at every sample. The loader's errors: test_scenario_errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "scenario_test_support.hpp"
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
using trajswarm::ImposedPose;
using trajswarm::InverseKinematics;
using trajswarm::KinematicsData;
using trajswarm::Obstacle;
using trajswarm::ObstacleShape;
using trajswarm::PathModel;
using trajswarm::Scenario;
using trajswarm::ScenarioSources;
using namespace trajswarm::test;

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
        const trajswarm::IkNearest next = ik.solve_nearest(pose.to_transform(), q, scenario.branch);
        if (!next.found) {
            ++result.unreachable;
            continue;
        }
        q = next.joints;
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
        const trajswarm::IkNearest nearest =
            ik.solve_nearest(imposed.pose.to_transform(), s.start_joints, s.branch);
        ASSERT_TRUE(nearest.found);
        const std::array<double, 6> q = nearest.joints;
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
