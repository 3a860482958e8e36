// The trajectory cost: breakdown consistency, hot-loop clearance against FCL, singularity penalty,
// determinism across threads, no allocation per evaluation, feasibility of the shipped scenarios.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <thread>

#include "allocation_counter.hpp"
#include "test_support.hpp"
#include "trajswarm/collision/fcl_distance.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

using namespace trajswarm;

namespace {

// A scenario through three joint configurations (start, via, goal), built without a file.
Scenario scenario_through(const std::array<double, 6>& start, const std::array<double, 6>& via,
                          const std::array<double, 6>& goal, std::vector<Obstacle> obstacles = {}) {
    Scenario sc;
    sc.name = "programmatic";
    sc.robot = test::load_kr15();
    InverseKinematics ik(sc.robot);
    const char* names[] = {"start", "via", "goal"};
    int i = 0;
    for (const auto* q : {&start, &via, &goal}) {
        ImposedPose ip;
        ip.name = names[i++];
        ip.pose = Pose::from_transform(flange_transform(sc.robot, {q->begin(), q->end()}));
        sc.imposed.push_back(ip);
        sc.path.imposed.push_back(ip.pose);
    }
    sc.start_joints = start;
    sc.branch = ik.branch_of(start.data());
    sc.path.free_control_points = 6;
    sc.path.workspace_min = Eigen::Vector3d(-1.6, -1.6, -0.2);
    sc.path.workspace_max = Eigen::Vector3d(1.6, 1.6, 2.0);
    sc.samples = 64;
    sc.obstacles = std::move(obstacles);
    return sc;
}

const std::array<double, 6> kStart{0.6, -1.4, 0.3, 0.2, 0.9, 0.1};
const std::array<double, 6> kVia{0.0, -1.2, 0.2, 0.0, 1.0, 0.0};
const std::array<double, 6> kGoal{-0.6, -1.4, 0.3, -0.2, 0.9, -0.1};

Obstacle sphere_obstacle(const std::string& name, Eigen::Vector3d centre, double radius) {
    Obstacle o;
    o.name = name;
    o.shape = ObstacleShape::Sphere;
    o.radius = radius;
    o.pose.translation = centre;
    return o;
}

// The cost of the path's initial guess (the straight polyline through the imposed poses).
CostBreakdown evaluate_initial_guess(const CostModel& model, CostWorkspace& ws) {
    const Eigen::VectorXd x = model.path().initial_guess();
    return evaluate(model, x.data(), ws);
}

// A path through an obstacle: infeasible, with colliding samples, an obstacle term and a
// negative clearance.
void expect_through_an_obstacle(const CostBreakdown& c) {
    EXPECT_FALSE(c.feasible);
    EXPECT_GT(c.colliding_samples, 0);
    EXPECT_GT(c.obstacle, 0);
    EXPECT_LT(c.min_clearance, 0);
}

}  // namespace

TEST(TrajectoryCost, BreakdownIsTheWeightedSumAndPassesThroughImposedPoses) {
    const Scenario sc = scenario_through(kStart, kVia, kGoal);
    const CostModel model(sc);
    CostWorkspace ws(model);
    const CostBreakdown c = evaluate_initial_guess(model, ws);
    const CostWeights& w = sc.weights;
    EXPECT_DOUBLE_EQ(c.total,
                     w.execution_time * c.execution_time + w.joint_distance * c.joint_distance +
                         w.cartesian_length * c.cartesian_length + w.singularity * c.singularity +
                         w.obstacle * c.obstacle + c.penalty);
    EXPECT_TRUE(c.feasible);
    EXPECT_EQ(c.unreachable_samples + c.joint_limit_samples + c.colliding_samples, 0);
    EXPECT_GT(c.execution_time, 0);
    EXPECT_TRUE(std::isinf(c.min_clearance));  // no obstacles
    // First sample is the start configuration, the last reproduces the goal pose.
    for (int j = 0; j < 6; ++j)
        EXPECT_EQ(ws.joints(j, 0), kStart[j]);
    const Transform end =
        flange_transform(sc.robot, {ws.joints.col(63).data(), ws.joints.col(63).data() + 6});
    EXPECT_LT((end.translation - sc.imposed.back().pose.position).norm(), 1e-9);
    // Joint distance is the sum of |dq| over samples; Cartesian length of the sampled tool path.
    double jd = 0, len = 0;
    for (int k = 1; k < 64; ++k) {
        jd += (ws.joints.col(k) - ws.joints.col(k - 1)).cwiseAbs().sum();
        len += (ws.positions.col(k) - ws.positions.col(k - 1)).norm();
    }
    EXPECT_NEAR(c.joint_distance, jd, 1e-12);
    EXPECT_NEAR(c.cartesian_length, len, 1e-12);
    // The straight-line distance start -> via -> goal bounds the length from below.
    const double chord = (sc.imposed[1].pose.position - sc.imposed[0].pose.position).norm() +
                         (sc.imposed[2].pose.position - sc.imposed[1].pose.position).norm();
    EXPECT_GE(c.cartesian_length, chord - 1e-9);
}

TEST(TrajectoryCost, ObstacleOnThePathMakesItInfeasible) {
    // A sphere at the via's tool position: the path goes through it.
    Scenario probe = scenario_through(kStart, kVia, kGoal);
    const Eigen::Vector3d via_position = probe.imposed[1].pose.position;
    const Scenario sc = scenario_through(
        kStart, kVia, kGoal,
        {sphere_obstacle("ball", via_position + Eigen::Vector3d(0, 0, 0.3), 0.12)});
    const CostModel model(sc);
    CostWorkspace ws(model);
    const CostBreakdown c = evaluate_initial_guess(model, ws);
    expect_through_an_obstacle(c);
    EXPECT_GE(c.penalty, sc.penalties.collision * c.colliding_samples);
}

TEST(TrajectoryCost, PathThroughWristSingularityIsPenalised) {
    const std::array<double, 6> start{0.3, -1.2, 0.3, 0.0, 0.4, 0.0};
    const std::array<double, 6> singular_via{0.0, -1.2, 0.3, 0.0, 0.0, 0.0};  // q5 = 0
    const std::array<double, 6> regular_via{0.0, -1.2, 0.3, 0.0, 0.4, 0.0};
    const std::array<double, 6> goal{-0.3, -1.2, 0.3, 0.0, 0.4, 0.0};
    const Scenario singular = scenario_through(start, singular_via, goal);
    const Scenario regular = scenario_through(start, regular_via, goal);
    const CostModel singular_model(singular), regular_model(regular);
    CostWorkspace ws1(singular_model), ws2(regular_model);
    const Eigen::VectorXd x1 = singular_model.path().initial_guess();
    const Eigen::VectorXd x2 = regular_model.path().initial_guess();
    const CostBreakdown c1 = evaluate(singular_model, x1.data(), ws1);
    const CostBreakdown c2 = evaluate(regular_model, x2.data(), ws2);
    EXPECT_GT(c1.singularity, 0);
    EXPECT_LT(c1.min_manipulability, singular.penalties.manipulability_threshold);
    // Samples fall near, not exactly on, the via: manipulability drops by an order of magnitude.
    EXPECT_LT(c1.min_manipulability, 0.1 * c2.min_manipulability);
    EXPECT_EQ(c2.singularity, 0);
    EXPECT_GT(c2.min_manipulability, regular.penalties.manipulability_threshold);
    for (int k = 0; k < 64; ++k) {
        for (int j = 0; j < 6; ++j)
            ASSERT_TRUE(std::isfinite(ws1.joints(j, k)));
    }
}

TEST(TrajectoryCost, HotLoopClearanceEqualsFclOn10000RandomConfigurations) {
    std::vector<Obstacle> obstacles;
    obstacles.push_back(sphere_obstacle("ball", {0.9, 0.3, 0.8}, 0.15));
    Obstacle box;
    box.name = "crate";
    box.shape = ObstacleShape::Box;
    box.half_extents = Eigen::Vector3d(0.2, 0.3, 0.25);
    box.pose.translation = Eigen::Vector3d(0.7, -0.8, 0.4);
    box.pose.rotation =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 0.5, 0.8).normalized()).toRotationMatrix();
    obstacles.push_back(box);
    Obstacle pillar;
    pillar.name = "pillar";
    pillar.shape = ObstacleShape::Cylinder;
    pillar.radius = 0.1;
    pillar.length = 1.5;
    pillar.pose.translation = Eigen::Vector3d(-0.6, 0.9, 0.75);
    pillar.pose.rotation = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    obstacles.push_back(pillar);
    const Scenario sc = scenario_through(kStart, kVia, kGoal, obstacles);
    const CostModel model(sc);
    CostWorkspace ws(model);
    std::mt19937_64 rng(2026);
    double worst = 0;
    int separated = 0, penetrating = 0;
    for (int n = 0; n < 10000; ++n) {
        const auto q = test::random_in_limits(sc.robot, rng);
        const double ours = configuration_clearance(model, q.data(), ws);
        std::vector<WorldSphere> spheres;
        for (std::size_t s = 0; s < sc.robot.collision_spheres().size(); ++s) {
            spheres.push_back(
                {collision_sphere_centre(sc.robot, ws.kinematics, static_cast<int>(s)),
                 sc.robot.collision_spheres()[s].radius});
        }
        const double fcl = fcl_min_clearance(spheres, obstacles).clearance;
        worst = std::max(worst, std::abs(ours - fcl));
        (ours > 0 ? separated : penetrating)++;
    }
    EXPECT_LT(worst, 1e-9);
    EXPECT_GT(separated, 1000);
    EXPECT_GT(penetrating, 100);
}

TEST(TrajectoryCost, BitIdenticalOnDifferentThreadsAndRepeatedCalls) {
    const Scenario sc =
        scenario_through(kStart, kVia, kGoal, {sphere_obstacle("ball", {1.0, 0.0, 1.2}, 0.1)});
    const CostModel model(sc);
    std::mt19937_64 rng(17);
    std::vector<Eigen::VectorXd> xs;
    for (int i = 0; i < 200; ++i) {
        Eigen::VectorXd x(model.dimension());
        for (int d = 0; d < model.dimension(); ++d) {
            std::uniform_real_distribution<double> u(model.path().lower_bounds()[d],
                                                     model.path().upper_bounds()[d]);
            x[d] = u(rng);
        }
        xs.push_back(x);
    }
    auto run = [&](std::vector<CostBreakdown>& out) {
        CostWorkspace ws(model);
        for (const auto& x : xs)
            out.push_back(evaluate(model, x.data(), ws));
    };
    std::vector<CostBreakdown> a, b, c;
    run(a);
    std::thread t1([&] { run(b); });
    std::thread t2([&] { run(c); });
    t1.join();
    t2.join();
    for (std::size_t i = 0; i < xs.size(); ++i) {
        EXPECT_EQ(std::memcmp(&a[i].total, &b[i].total, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&a[i].total, &c[i].total, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&a[i].execution_time, &c[i].execution_time, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&a[i].min_clearance, &b[i].min_clearance, sizeof(double)), 0);
        EXPECT_EQ(a[i].feasible, c[i].feasible);
    }
}

TEST(TrajectoryCost, EvaluationAllocatesNothing) {
    const Scenario sc =
        scenario_through(kStart, kVia, kGoal, {sphere_obstacle("ball", {1.0, 0.0, 1.2}, 0.1)});
    const CostModel model(sc);
    CostWorkspace ws(model);
    const Eigen::VectorXd x = model.path().initial_guess();
    evaluate(model, x.data(), ws);  // warm up
    const long before = trajswarm::test::allocation_count();
    double sum = 0;
    for (int i = 0; i < 100; ++i)
        sum += evaluate(model, x.data(), ws).total;
    EXPECT_EQ(trajswarm::test::allocation_count() - before, 0);
    EXPECT_TRUE(std::isfinite(sum));
}

TEST(TrajectoryCost, CheckedEvaluationRejectsBadVectors) {
    const Scenario sc = scenario_through(kStart, kVia, kGoal);
    const CostModel model(sc);
    CostWorkspace ws(model);
    const Eigen::VectorXd guess = model.path().initial_guess();
    std::vector<double> x(guess.data(), guess.data() + guess.size());
    EXPECT_NO_THROW(evaluate_checked(model, x, ws));
    auto short_x = x;
    short_x.pop_back();
    EXPECT_THROW(evaluate_checked(model, short_x, ws), Error);
    auto nan_x = x;
    nan_x[3] = std::nan("");
    EXPECT_THROW(evaluate_checked(model, nan_x, ws), Error);
    auto out_x = x;
    out_x[0] = 99;
    EXPECT_THROW(evaluate_checked(model, out_x, ws), Error);
}

namespace {

Scenario shipped(const std::string& name) {
    return load_scenario(test::deploy_path("scenarios/" + name + ".yaml"));
}

// The initial guess with every free control point raised to at least `z`: a detour over the
// obstacles of the shipped scenarios.
Eigen::VectorXd lifted_guess(const CostModel& model, double z) {
    Eigen::VectorXd x = model.path().initial_guess();
    const int free_points = static_cast<int>(model.path().free_indices().size());
    for (int k = 0; k < free_points; ++k)
        x[3 * k + 2] = std::max(x[3 * k + 2], z);
    return x;
}

}  // namespace

TEST(TrajectoryCost, DefaultGuessCollidesInObstacleScenariosAndADetourIsFeasible) {
    for (const std::string name : {"one_obstacle", "two_obstacles"}) {
        SCOPED_TRACE(name);
        const Scenario sc = shipped(name);
        const CostModel model(sc);
        CostWorkspace ws(model);
        const CostBreakdown initial = evaluate_initial_guess(model, ws);
        expect_through_an_obstacle(initial);
        const Eigen::VectorXd detour = lifted_guess(model, 0.95);
        const CostBreakdown lifted = evaluate(model, detour.data(), ws);
        EXPECT_TRUE(lifted.feasible);
        EXPECT_GT(lifted.min_clearance, 0);
        EXPECT_LT(lifted.total, initial.total);
    }
    // Without obstacles the default guess is feasible.
    const Scenario free = shipped("free");
    const CostModel model(free);
    CostWorkspace ws(model);
    const CostBreakdown c = evaluate_initial_guess(model, ws);
    EXPECT_TRUE(c.feasible);
    EXPECT_EQ(c.obstacle, 0);
}

TEST(TrajectoryCost, TunnellingBetweenSamplesIsPenalised) {
    // Four samples: the tool jumps about half a metre between samples, over a small ball placed on
    // the chord between two of them. Every sample is clear; the segment is not certified.
    Scenario probe = scenario_through(kStart, kVia, kGoal);
    probe.samples = 4;
    const CostModel probe_model(probe);
    CostWorkspace probe_ws(probe_model);
    const Eigen::VectorXd x = probe_model.path().initial_guess();
    evaluate(probe_model, x.data(), probe_ws);
    const Eigen::Vector3d mid = 0.5 * (probe_ws.positions.col(1) + probe_ws.positions.col(2));

    Scenario sc = scenario_through(kStart, kVia, kGoal, {sphere_obstacle("pebble", mid, 0.04)});
    sc.samples = 4;
    const CostModel model(sc);
    CostWorkspace ws(model);
    const CostBreakdown c = evaluate(model, x.data(), ws);
    EXPECT_EQ(c.colliding_samples, 0);
    EXPECT_GT(c.min_clearance, 0);
    EXPECT_GE(c.uncertified_segments, 1);
    EXPECT_GE(c.penalty, sc.penalties.collision * c.uncertified_segments);
    EXPECT_GT(c.obstacle, 0);
    // The same path sampled densely does collide: the penalty was warranted.
    sc.samples = 256;
    const CostModel dense_model(sc);
    CostWorkspace dense_ws(dense_model);
    EXPECT_GT(evaluate(dense_model, x.data(), dense_ws).colliding_samples, 0);
}
