// Regression tests for "the trajectory that is scored is the trajectory that runs": each fails on
// the code before it (commit d8d1a48) and pins one item of the contract in docs/cost.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_check.hpp"
#include "trajswarm/problem/trajectory_export.hpp"
#include "trajswarm/robot/inverse_kinematics.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm::test {
namespace {

// A shipped scenario with one text replaced (the robot files resolved from the shipped folder).
ScenarioSources edited(const std::string& relative, const std::string& from,
                       const std::string& to) {
    ScenarioSources sources = read_scenario_sources(deploy_path("scenarios/" + relative));
    const std::size_t at = sources.yaml.find(from);
    if (at == std::string::npos)
        throw std::runtime_error("test edit: '" + from + "' not in " + relative);
    sources.yaml.replace(at, from.size(), to);
    return sources;
}

PlanResult plan_with(const CostModel& model, const std::string& algorithm, std::uint64_t seed,
                     std::uint64_t evaluations = 20000) {
    PlanOptions options;
    options.algorithm = algorithm;
    options.seed = seed;
    options.threads = 1;
    options.budget.max_evaluations = evaluations;
    return plan(model, options);
}

std::string expect_refused(const ScenarioSources& sources) {
    try {
        build_scenario(sources);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "build_scenario accepted:\n" << sources.yaml;
    return "";
}

}  // namespace

// Item 1: a joint that must pass its limit is out of limits, never re-wrapped by 2 pi. q1 is
// walked past its upper limit (3.23 rad) in small steps: solve_nearest (the old path following)
// jumps to the 2 pi equivalent near -3.0; solve_continuous reports kOutsideLimits.
TEST(TrajectoryTruth, PathFollowingNeverRewrapsAJoint) {
    const RobotModel robot = load_kr15();
    const InverseKinematics ik(robot);
    std::array<double, 6> q = {3.0, -0.8, 0.4, 0.3, 0.7, -0.2};
    const IkBranch branch = ik.branch_of(q.data());
    KinematicsData data(robot);
    bool saw_outside = false;
    std::array<double, 6> previous = q;
    for (int step = 1; step <= 60; ++step) {
        std::array<double, 6> target_q = q;
        target_q[0] = 3.0 + 0.01 * step;  // passes 3.2289 at step 23
        forward_kinematics(robot, target_q.data(), data);
        const IkContinuation next = ik.solve_continuous(data.flange, previous, branch);
        const IkStatus status = next.status;
        const Joints out = next.joints;
        ASSERT_NE(status, IkStatus::kUnreachable);
        for (int j = 0; j < 6; ++j)
            EXPECT_LE(std::abs(out[j] - previous[j]), 0.05) << "step " << step << " joint " << j;
        if (target_q[0] > robot.limits()[0].upper) {
            EXPECT_EQ(status, IkStatus::kOutsideLimits) << "step " << step;
            saw_outside = true;
            // What the old path following did: a full turn of axis 1 between two samples.
            const IkNearest wrapped = ik.solve_nearest(data.flange, previous, branch);
            ASSERT_TRUE(wrapped.found);
            EXPECT_GT(std::abs(wrapped.joints[0] - previous[0]), 6.0);
        } else {
            EXPECT_EQ(status, IkStatus::kOk) << "step " << step;
        }
        previous = out;
    }
    EXPECT_TRUE(saw_outside);
}

// Items 1-2, the reported case: the transfer via of two_obstacles moved behind the robot and PSO
// seed 1. Before, the result said feasible while its rows took q1 to -3.74 rad (limit 3.23).
// Now whatever the verdict, it is the truth of the rows.
TEST(TrajectoryTruth, ViaBehindTheRobotIsHonest) {
    const Scenario scenario = build_scenario(
        edited("two_obstacles.yaml", "position: [1.2, 0.0, 0.7]", "position: [-1.2, 0.0, 0.7]"));
    const CostModel model(scenario);
    const PlanResult result = plan_with(model, "pso", 1);
    const ExportedTrajectory t = export_trajectory(model, result.x);
    const TrajectoryVerdict& v = t.verdict;
    const RobotModel& robot = model.robot();
    bool rows_in_limits = true;
    double worst_step = 0;
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
        rows_in_limits &= robot.within_limits(t.rows[i].q.data(), 1e-9);
        if (i > 0) {
            for (int j = 0; j < 6; ++j)
                worst_step = std::max(worst_step, std::abs(t.rows[i].q[j] - t.rows[i - 1].q[j]));
        }
    }
    EXPECT_EQ(v.feasible, v.reasons.empty());
    if (v.feasible) {
        EXPECT_TRUE(rows_in_limits);
        EXPECT_LT(worst_step, 0.05);  // 4 ms at most 10.7 rad/s: no 2 pi jump
    } else {
        EXPECT_FALSE(v.reasons.empty());
    }
    EXPECT_EQ(v.rows_outside_position_limits == 0, rows_in_limits);
    // PSO seed 1 finds a feasible path here now (the cost sees the limit between its samples).
    EXPECT_TRUE(v.feasible) << (v.reasons.empty() ? "" : v.reasons.front());
}

// Item 2: the verdict is taken on the rows, so damaging the rows changes it, and says why.
TEST(TrajectoryTruth, VerdictComesFromTheRows) {
    const Scenario scenario = load_scenario(deploy_path("scenarios/two_obstacles.yaml"));
    const CostModel model(scenario);
    PlanResult result = plan_with(model, "pso", 2, 6000);
    const ExportedTrajectory t = export_trajectory(model, result.x);
    ASSERT_TRUE(t.verdict.feasible) << t.verdict.reasons.front();
    EXPECT_TRUE(t.cost.feasible);
    const double rate = t.rate_hz;

    // A row past joint 1's upper limit.
    std::vector<TrajectoryRow> rows = t.rows;
    rows[rows.size() / 2].q[0] = model.robot().limits()[0].upper + 0.01;
    TrajectoryVerdict v = check_trajectory(model, rows, rate, true);
    EXPECT_FALSE(v.feasible);
    EXPECT_EQ(v.rows_outside_position_limits, 1);
    ASSERT_FALSE(v.reasons.empty());
    EXPECT_NE(v.reasons.front().find("joint_1"), std::string::npos) << v.reasons.front();

    // A 2 pi jump of joint 6 (within its +-6.11 range) between two rows.
    rows = t.rows;
    for (std::size_t i = rows.size() / 2; i < rows.size(); ++i)
        rows[i].q[5] += (rows[i].q[5] > 0 ? -2.0 : 2.0) * M_PI;
    v = check_trajectory(model, rows, rate, true);
    EXPECT_FALSE(v.feasible);
    EXPECT_GT(v.max_step_ratio, 10.0);

    // The goal missed by 2 mm (the last row moved).
    rows = t.rows;
    rows.back().q[0] += 0.002 / 1.2;
    v = check_trajectory(model, rows, rate, true);
    EXPECT_FALSE(v.feasible);
    ASSERT_FALSE(v.imposed.empty());
    EXPECT_GT(v.imposed.back().position_error, 1e-3);

    // Two rows clear on either side of the crate, joined by a straight joint-space motion that
    // crosses it: the swept check must catch it (the rows alone do not collide).
    rows = t.rows;
    std::vector<TrajectoryRow> jump = {rows.front(), rows.back()};
    jump[1].t = 1.0 / rate;
    v = check_trajectory(model, jump, rate, true);
    EXPECT_FALSE(v.feasible);
    EXPECT_GT(v.min_row_clearance, 0.0);
    EXPECT_GT(v.colliding_rows + v.uncertified_segments, 0);

    // An unreachable dense path is never feasible.
    v = check_trajectory(model, t.rows, rate, false);
    EXPECT_FALSE(v.feasible);
}

// Item 3: the cost's time is the exported time (the suite's figures: docs/results.md). Before,
// orientation changes made the exported duration 1.45x the cost's (up to 3.2x).
TEST(TrajectoryTruth, ExportedTimeIsTheCostsTime) {
    for (const char* name : {"suite/orient_90.yaml", "suite/vias_4_orient.yaml", "free.yaml"}) {
        SCOPED_TRACE(name);
        const Scenario scenario = load_scenario(deploy_path(std::string("scenarios/") + name));
        const CostModel model(scenario);
        const PlanResult result = plan_with(model, "pso", 1);
        const ExportedTrajectory t = export_trajectory(model, result.x);
        EXPECT_NEAR(t.cost.execution_time, result.cost.execution_time, 1e-12);
        EXPECT_LE(t.time_ratio(), 1.10);
        EXPECT_GE(t.time_ratio(), 0.95);
        EXPECT_TRUE(t.verdict.feasible) << (t.verdict.reasons.empty() ? "" : t.verdict.reasons[0]);
    }
}

// Item 4: the tool does not stop at a via: the TCP speed at the via is not a dip to a few percent
// of the peak (before: 0.09 against 1.4 m/s on an orientation change at the via).
TEST(TrajectoryTruth, ToolKeepsMovingThroughAVia) {
    const Scenario scenario = load_scenario(deploy_path("scenarios/suite/orient_90.yaml"));
    const CostModel model(scenario);
    const PlanResult result = plan_with(model, "pso", 1);
    const ExportedTrajectory t = export_trajectory(model, result.x);
    ASSERT_EQ(t.verdict.imposed.size(), 3u);
    const double via_time = t.verdict.imposed[1].time;
    double peak = 0, at_via = 0, closest = 1e9;
    for (std::size_t i = 1; i < t.rows.size(); ++i) {
        const double speed = (t.rows[i].position - t.rows[i - 1].position).norm() * t.rate_hz;
        peak = std::max(peak, speed);
        if (std::abs(t.rows[i].t - via_time) < closest) {
            closest = std::abs(t.rows[i].t - via_time);
            at_via = speed;
        }
    }
    EXPECT_GT(peak, 0.3);
    EXPECT_GT(at_via, 0.25 * peak) << "TCP speed " << at_via << " m/s at the via, peak " << peak;
}

// Item 5: with a tool, the path, the imposed poses and the exported pose columns are the TCP's,
// and the tool's spheres are collision spheres.
TEST(TrajectoryTruth, ToolCentrePointAndVolume) {
    const Scenario scenario = load_scenario(deploy_path("scenarios/suite/pallet_gripper.yaml"));
    ASSERT_TRUE(scenario.has_tool);
    const RobotModel& robot = scenario.robot;
    const RobotModel bare = load_kr15();
    // FK with the tool = bare FK * tcp.
    std::mt19937_64 rng(3);
    const InverseKinematics ik(robot);
    for (int i = 0; i < 200; ++i) {
        const std::array<double, 6> q = random_in_limits(robot, rng);
        const std::vector<double> qv(q.begin(), q.end());
        const Transform with_tool = flange_transform(robot, qv);
        const Transform expected = flange_transform(bare, qv) * scenario.tool.tcp_from_flange;
        EXPECT_LT((with_tool.translation - expected.translation).norm(), 1e-12);
        EXPECT_LT((with_tool.rotation - expected.rotation).norm(), 1e-12);
        // The IK solves for the TCP.
        const IkNearest back = ik.solve_nearest(with_tool, q);
        ASSERT_TRUE(back.found);
        for (int j = 0; j < 6; ++j)
            EXPECT_NEAR(back.joints[j], q[j], 1e-7);
    }
    int tool_spheres = 0;
    for (const CollisionSphere& s : robot.collision_spheres())
        tool_spheres += s.link_name == "gripper";
    EXPECT_EQ(tool_spheres, 2);

    const CostModel model(scenario);
    const PlanResult result = plan_with(model, "pso", 1);
    const ExportedTrajectory t = export_trajectory(model, result.x);
    EXPECT_TRUE(t.verdict.feasible) << (t.verdict.reasons.empty() ? "" : t.verdict.reasons[0]);
    // The exported x, y, z are the TCP: the first row is the start pose, 3 cm over the pallet.
    EXPECT_LT((t.rows.front().position - scenario.imposed.front().pose.position).norm(), 1e-9);
    EXPECT_NEAR(t.rows.front().position.z(), 0.43, 1e-9);

    // A tool sphere inside the pallet at the start is refused by name.
    const std::string message = expect_refused(edited("suite/pallet_gripper.yaml",
                                                      "{position: [0, 0, 0.14], radius: 0.035}",
                                                      "{position: [0, 0, 0.14], radius: 0.12}"));
    EXPECT_NE(message.find("'gripper'"), std::string::npos) << message;
}

// Item 6: a floor under the base is a plane with the base as an allowed contact; without it the
// scenario is refused with a hint; the distance is height - radius.
TEST(TrajectoryTruth, PlanesAndAllowedContacts) {
    const Scenario scenario = load_scenario(deploy_path("scenarios/suite/wall_direct.yaml"));
    const CostModel model(scenario);
    ASSERT_EQ(scenario.obstacles.front().shape, ObstacleShape::Plane);
    const Obstacle& floor = scenario.obstacles.front();
    EXPECT_NEAR(signed_distance(floor, Eigen::Vector3d(0.3, -2.0, 0.5), 0.1), 0.4, 1e-15);
    EXPECT_NEAR(signed_distance(floor, Eigen::Vector3d(0.3, -2.0, -0.5), 0.1), -0.6, 1e-15);
    // The base's pairs with the floor are not checked, every other pair is.
    int inactive = 0;
    for (std::size_t s = 0; s < scenario.robot.collision_spheres().size(); ++s) {
        const bool base = scenario.robot.collision_spheres()[s].link_name == "base_link";
        const bool active = model.active_pairs()[s * scenario.obstacles.size()];
        EXPECT_EQ(active, !base);
        inactive += !active;
    }
    EXPECT_GT(inactive, 0);
    const std::string message =
        expect_refused(edited("suite/wall_direct.yaml", "    allowed_contacts: [base_link]\n", ""));
    EXPECT_NE(message.find("obstacle 'floor' intersects the robot's link 'base_link'"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("allowed_contacts"), std::string::npos) << message;
    const std::string unknown = expect_refused(edited(
        "suite/wall_direct.yaml", "allowed_contacts: [base_link]", "allowed_contacts: [bsae]"));
    EXPECT_NE(unknown.find("'bsae' is not a link of the robot"), std::string::npos) << unknown;
    const std::string zero =
        expect_refused(edited("suite/wall_direct.yaml", "normal: [0, 0, 1]", "normal: [0, 0, 0]"));
    EXPECT_NE(zero.find("obstacles[0].normal: a zero normal defines no plane"), std::string::npos)
        << zero;

    const PlanResult result = plan_with(model, "pso", 1);
    const ExportedTrajectory t = export_trajectory(model, result.x);
    EXPECT_TRUE(t.verdict.feasible) << (t.verdict.reasons.empty() ? "" : t.verdict.reasons[0]);
    EXPECT_GT(t.verdict.min_swept_clearance, 0.0);
}

// Item 7: vias: [] plans start to goal.
TEST(TrajectoryTruth, DirectMovePlans) {
    const Scenario scenario = build_scenario(
        edited("free.yaml",
               "vias:\n  - name: transfer\n    position: [1.2, 0.0, 0.7]\n    orientation: [0.0, "
               "1.0, 0.0, 0.0]\n",
               "vias: []\n"));
    EXPECT_EQ(scenario.imposed.size(), 2u);
    const CostModel model(scenario);
    const PlanResult result = plan_with(model, "ga", 1);
    const ExportedTrajectory t = export_trajectory(model, result.x);
    EXPECT_TRUE(t.verdict.feasible) << (t.verdict.reasons.empty() ? "" : t.verdict.reasons[0]);
    EXPECT_EQ(t.verdict.imposed.size(), 2u);
}

// Item 8: an imposed pose inside an obstacle's clearance margin is reported by name and number.
TEST(TrajectoryTruth, WarningsNameThePoseAndTheNumber) {
    const Scenario scenario = build_scenario(
        edited("one_obstacle.yaml", "position: [1.2, 0.0, 0.7]", "position: [1.05, -0.35, 0.735]"));
    ASSERT_FALSE(scenario.warnings.empty());
    const std::string& w = scenario.warnings.front();
    EXPECT_NE(w.find("via 'transfer'"), std::string::npos) << w;
    EXPECT_NE(w.find("obstacle 'pillar'"), std::string::npos) << w;
    EXPECT_NE(w.find("clearance margin of 0.05 m"), std::string::npos) << w;
    EXPECT_TRUE(load_scenario(deploy_path("scenarios/two_obstacles.yaml")).warnings.empty());
}

// Bad input for the new keys: a clear message each.
TEST(TrajectoryTruth, BadToolAndPlaneInputIsRefused) {
    const std::string tool =
        "tool:\n  name: probe\n  tcp: {position: [0, 0, 0.1]}\n  spheres: SPHERES\nstart:";
    auto with_tool = [&](const std::string& spheres) {
        std::string text = tool;
        text.replace(text.find("SPHERES"), 7, spheres);
        return edited("free.yaml", "start:", text);
    };
    EXPECT_NE(expect_refused(with_tool("[]")).find("tool.spheres: expected a list of at least one"),
              std::string::npos);
    EXPECT_NE(expect_refused(with_tool("[{position: [0, 0, 0.05], radius: 0}]"))
                  .find("tool.spheres[0].radius: must be positive"),
              std::string::npos);
    EXPECT_NE(expect_refused(with_tool("[{position: [0, .nan, 0.05], radius: 0.02}]"))
                  .find("NaN or infinity is not allowed"),
              std::string::npos);
    const std::string unknown =
        expect_refused(edited("free.yaml", "start:", "tool:\n  tpc: 1\nstart:"));
    EXPECT_NE(unknown.find("did you mean 'tcp'"), std::string::npos) << unknown;
    EXPECT_NE(expect_refused(edited("free.yaml", "obstacles: []",
                                    "obstacles:\n  - {name: f, shape: plane, position: [0, 0, 0], "
                                    "normal: [0, .inf, 1]}"))
                  .find("NaN or infinity is not allowed"),
              std::string::npos);
}

}  // namespace trajswarm::test
