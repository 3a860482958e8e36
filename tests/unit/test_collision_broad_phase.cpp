// The cost's broad phase (issue 18): its bounds against FCL on random configurations, and
// evaluate() with the broad phase against the exhaustive loop (CollisionSearch::kExhaustive),
// bit for bit, on random candidates of every shipped scenario and of cluttered scenes where most
// obstacles are out of reach, or where the dropped obstacles must be taken after all.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "../support/cost_candidates.hpp"
#include "test_support.hpp"
#include "trajswarm/collision/fcl_distance.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"
#include "trajswarm/robot/kinematics.hpp"

using namespace trajswarm;

namespace {

using test::unit;

Obstacle random_obstacle(std::mt19937_64& rng, double min_range, double max_range, int index) {
    Obstacle o;
    o.name = "clutter_" + std::to_string(index);
    const int shape = static_cast<int>(rng() % 3);
    const double range = min_range + (max_range - min_range) * unit(rng);
    const double azimuth = 2 * M_PI * unit(rng);
    o.pose.translation = Eigen::Vector3d(range * std::cos(azimuth), range * std::sin(azimuth),
                                         0.1 + 1.4 * unit(rng));
    o.pose.rotation =
        Eigen::AngleAxisd(2 * M_PI * unit(rng),
                          Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, 1.0).normalized())
            .toRotationMatrix();
    if (shape == 0) {
        o.shape = ObstacleShape::Sphere;
        o.radius = 0.03 + 0.1 * unit(rng);
    } else if (shape == 1) {
        o.shape = ObstacleShape::Box;
        o.half_extents =
            Eigen::Vector3d(0.03 + 0.1 * unit(rng), 0.03 + 0.1 * unit(rng), 0.03 + 0.2 * unit(rng));
    } else {
        o.shape = ObstacleShape::Cylinder;
        o.radius = 0.03 + 0.08 * unit(rng);
        o.length = 0.1 + 0.5 * unit(rng);
    }
    return o;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// Every field of the breakdown, to the bit.
void expect_identical(const CostBreakdown& a, const CostBreakdown& b) {
    EXPECT_TRUE(same_bits(a.total, b.total)) << a.total << " vs " << b.total;
    EXPECT_TRUE(same_bits(a.execution_time, b.execution_time));
    EXPECT_TRUE(same_bits(a.joint_distance, b.joint_distance));
    EXPECT_TRUE(same_bits(a.cartesian_length, b.cartesian_length));
    EXPECT_TRUE(same_bits(a.singularity, b.singularity));
    EXPECT_TRUE(same_bits(a.obstacle, b.obstacle)) << a.obstacle << " vs " << b.obstacle;
    EXPECT_TRUE(same_bits(a.penalty, b.penalty));
    EXPECT_TRUE(same_bits(a.min_clearance, b.min_clearance))
        << a.min_clearance << " vs " << b.min_clearance;
    EXPECT_TRUE(same_bits(a.min_manipulability, b.min_manipulability));
    EXPECT_EQ(a.unreachable_samples, b.unreachable_samples);
    EXPECT_EQ(a.joint_limit_samples, b.joint_limit_samples);
    EXPECT_EQ(a.colliding_samples, b.colliding_samples);
    EXPECT_EQ(a.uncertified_segments, b.uncertified_segments);
    EXPECT_EQ(a.feasible, b.feasible);
}

struct Comparison {
    int candidates = 0, colliding = 0, uncertified = 0, penalised = 0;
};

Comparison compare_modes(const Scenario& sc, int count, std::uint64_t seed) {
    const CostModel fast(sc, CollisionSearch::kBroadPhase);
    const CostModel exhaustive(sc, CollisionSearch::kExhaustive);
    CostWorkspace fast_ws(fast), exhaustive_ws(exhaustive);
    Comparison c;
    for (const auto& x : test::cost_candidates(fast, count, seed)) {
        const CostBreakdown a = evaluate(fast, x.data(), fast_ws);
        const CostBreakdown b = evaluate(exhaustive, x.data(), exhaustive_ws);
        expect_identical(a, b);
        ++c.candidates;
        c.colliding += b.colliding_samples > 0;
        c.uncertified += b.uncertified_segments > 0;
        c.penalised += b.obstacle > 0;
    }
    return c;
}

Scenario cluttered(const std::string& base, int near, int far, std::uint64_t seed) {
    Scenario sc = load_scenario(test::deploy_path("scenarios/" + base));
    std::mt19937_64 rng(seed);
    for (int i = 0; i < near; ++i)
        sc.obstacles.push_back(random_obstacle(rng, 0.6, 1.5, i));
    for (int i = 0; i < far; ++i)
        sc.obstacles.push_back(random_obstacle(rng, 2.2, 3.0, near + i));
    return sc;
}

}  // namespace

// Every (sphere, obstacle) distance FCL gives is at least the broad phase's bound for the sphere's
// body, and at least the static bound (the one that drops obstacles out of reach).
TEST(CollisionBroadPhase, BoundsNeverExceedFclDistancesOnRandomConfigurations) {
    const Scenario sc = cluttered("two_obstacles.yaml", 30, 30, 7);
    const CostModel model(sc);
    const CollisionBroadPhase& broad = model.broad_phase();
    KinematicsData data(sc.robot);
    std::mt19937_64 rng(18);
    int pairs = 0, tight = 0, penetrating = 0;
    for (int n = 0; n < 400; ++n) {
        const auto q = test::random_in_limits(sc.robot, rng);
        forward_kinematics(sc.robot, q.data(), data);
        for (std::size_t b = 0; b < broad.bodies().size(); ++b) {
            const CollisionBody& body = broad.bodies()[b];
            const Eigen::Vector3d centre = data.frames[body.link_index] * body.centre;
            for (std::size_t o = 0; o < sc.obstacles.size(); ++o) {
                if (!broad.active(b, o))
                    continue;
                const double coarse = broad.lower_bound(model.obstacle_queries(), b, o, centre,
                                                        std::numeric_limits<double>::infinity());
                const double fine = broad.lower_bound(model.obstacle_queries(), b, o, centre,
                                                      -std::numeric_limits<double>::infinity());
                for (int s = body.first_sphere; s < body.end_sphere; ++s) {
                    const Eigen::Vector3d c = collision_sphere_centre(sc.robot, data, s);
                    const double d = fcl_signed_distance(sc.obstacles[o], c,
                                                         sc.robot.collision_spheres()[s].radius);
                    EXPECT_LE(coarse, d);
                    EXPECT_LE(fine, d);
                    EXPECT_LE(broad.static_bound(b, o), d);
                    ++pairs;
                    tight += d - fine < 0.05;
                    penetrating += d < 0;
                }
            }
        }
    }
    EXPECT_GT(pairs, 100000);
    EXPECT_GT(tight, 500);  // the bounds are not vacuous
    EXPECT_GT(penetrating, 500);
    // The far clutter (2.2-3 m from the base axis) is out of reach and dropped; the near is not.
    EXPECT_EQ(broad.dropped_obstacles().size(), 30u);
    EXPECT_EQ(broad.near_obstacles().size(), 32u);
}

TEST(CollisionBroadPhase, SameCostsAsTheExhaustiveLoopOnEveryShippedScenario) {
    std::vector<std::string> names = {"free.yaml", "one_obstacle.yaml", "two_obstacles.yaml"};
    for (const auto& entry :
         std::filesystem::directory_iterator(test::deploy_path("scenarios/suite"))) {
        names.push_back("suite/" + entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    Comparison total;
    std::uint64_t seed = 40;
    for (const auto& name : names) {
        SCOPED_TRACE(name);
        const Comparison c =
            compare_modes(load_scenario(test::deploy_path("scenarios/" + name)), 40, seed++);
        total.candidates += c.candidates;
        total.colliding += c.colliding;
        total.uncertified += c.uncertified;
        total.penalised += c.penalised;
    }
    EXPECT_EQ(total.candidates, 40 * static_cast<int>(names.size()));
    EXPECT_GT(total.colliding, 100);
    EXPECT_GT(total.uncertified, 50);
    EXPECT_GT(total.penalised, 200);
}

TEST(CollisionBroadPhase, SameCostsAsTheExhaustiveLoopInClutter) {
    // Near and far clutter on the shipped obstacles, and far clutter alone: without any obstacle
    // in reach, the clearance is the dropped obstacles' and they must be taken after all.
    for (const auto& [near, far] : {std::pair{20, 100}, std::pair{0, 60}, std::pair{100, 0}}) {
        SCOPED_TRACE(std::to_string(near) + " near, " + std::to_string(far) + " far");
        const Scenario base = cluttered("two_obstacles.yaml", near, far, 100 + near + far);
        Scenario sc = base;
        if (near == 0)
            sc.obstacles.erase(sc.obstacles.begin(), sc.obstacles.begin() + 2);
        const Comparison c = compare_modes(sc, 60, 5 + near);
        EXPECT_EQ(c.candidates, 60);
        if (near > 0)
            EXPECT_GT(c.penalised, 10);
        else
            EXPECT_EQ(c.penalised, 0);
    }
}
