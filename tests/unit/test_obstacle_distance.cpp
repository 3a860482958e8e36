// signed_distance (closed forms, obstacle.hpp) against analytic hand cases and against FCL
// (fcl_distance.hpp), plus obstacle validation and the FCL batch clearance.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <fcl/fcl.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "trajswarm/collision/fcl_distance.hpp"
#include "trajswarm/collision/obstacle.hpp"
#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

constexpr double kFclTolerance = 1e-9;
constexpr double kAnalyticTolerance = 1e-12;

// A generic rotation (no axis-aligned symmetry), so a transposed rotation or a swapped axis in
// signed_distance shows up in the hand cases.
Transform generic_pose() {
    Transform pose;
    pose.rotation =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
    pose.translation = Eigen::Vector3d(0.3, -1.2, 2.5);
    return pose;
}

Obstacle make_obstacle(const char* name, ObstacleShape shape, const Transform& pose) {
    Obstacle obstacle;
    obstacle.name = name;
    obstacle.shape = shape;
    obstacle.pose = pose;
    return obstacle;
}

Obstacle make_sphere(double radius, const Transform& pose = generic_pose()) {
    Obstacle obstacle = make_obstacle("ball", ObstacleShape::Sphere, pose);
    obstacle.radius = radius;
    return obstacle;
}

Obstacle make_box(const Eigen::Vector3d& half_extents, const Transform& pose = generic_pose()) {
    Obstacle obstacle = make_obstacle("crate", ObstacleShape::Box, pose);
    obstacle.half_extents = half_extents;
    return obstacle;
}

Obstacle make_cylinder(double radius, double length, const Transform& pose = generic_pose()) {
    Obstacle obstacle = make_obstacle("pillar", ObstacleShape::Cylinder, pose);
    obstacle.radius = radius;
    obstacle.length = length;
    return obstacle;
}

// Sphere centre in the world for a centre given in the obstacle frame.
Eigen::Vector3d world_point(const Obstacle& obstacle, const Eigen::Vector3d& local) {
    return obstacle.pose * local;
}

// One hand case: the sphere centre in the obstacle frame, its radius, the analytic answer.
void expect_hand_case(const Obstacle& obstacle, const Eigen::Vector3d& local_centre,
                      double sphere_radius, double expected) {
    const Eigen::Vector3d centre = world_point(obstacle, local_centre);
    SCOPED_TRACE(std::string(to_string(obstacle.shape)) + " local centre (" +
                 std::to_string(local_centre.x()) + ", " + std::to_string(local_centre.y()) + ", " +
                 std::to_string(local_centre.z()) + ")");
    EXPECT_NEAR(signed_distance(obstacle, centre, sphere_radius), expected, kAnalyticTolerance);
    EXPECT_NEAR(signed_distance(make_obstacle_query(obstacle), centre, sphere_radius), expected,
                kAnalyticTolerance);
    // FCL agrees on the same hand cases, separated or not.
    EXPECT_NEAR(fcl_signed_distance(obstacle, centre, sphere_radius), expected, kFclTolerance);
    EXPECT_EQ(fcl_in_collision(obstacle, centre, sphere_radius), expected <= 0.0);
}

TEST(ObstacleDistanceHandCases, SphereSphere) {
    const Obstacle ball = make_sphere(0.5);
    // 3-4-5 offset: centre distance 5, gap 5 - 0.5 - 0.25.
    expect_hand_case(ball, Eigen::Vector3d(3.0, 4.0, 0.0), 0.25, 4.25);
    // Overlap: centres 0.5 apart, radii 0.5 + 0.25, penetration 0.25.
    expect_hand_case(ball, Eigen::Vector3d(0.0, 0.3, 0.4), 0.25, -0.25);
    // Concentric: penetration is the sum of the radii.
    expect_hand_case(ball, Eigen::Vector3d::Zero(), 0.25, -0.75);
}

TEST(ObstacleDistanceHandCases, BoxFaceEdgeCorner) {
    const Obstacle crate = make_box(Eigen::Vector3d(0.5, 1.0, 2.0));
    // Facing the +x face, 0.7 away, anywhere over the face.
    expect_hand_case(crate, Eigen::Vector3d(1.2, -0.6, 1.5), 0.2, 0.5);
    // Facing the -z face.
    expect_hand_case(crate, Eigen::Vector3d(0.1, 0.9, -2.9), 0.3, 0.6);
    // Nearest the edge x = 0.5, y = 1: offsets (0.3, 0.4), distance 0.5.
    expect_hand_case(crate, Eigen::Vector3d(0.8, 1.4, -0.7), 0.1, 0.4);
    // Nearest the corner (-0.5, 1, -2): offsets (0.2, 0.3, 0.6), distance 0.7.
    expect_hand_case(crate, Eigen::Vector3d(-0.7, 1.3, -2.6), 0.25, 0.45);
}

TEST(ObstacleDistanceHandCases, BoxPenetration) {
    const Obstacle crate = make_box(Eigen::Vector3d(0.5, 1.0, 2.0));
    // Centre outside, 0.1 from the +x face, radius 0.3: penetration 0.2.
    expect_hand_case(crate, Eigen::Vector3d(0.6, 0.2, -1.0), 0.3, -0.2);
    // Centre inside, nearest face +x at 0.2 (others 0.9 and 1.5): penetration 0.2 + radius.
    expect_hand_case(crate, Eigen::Vector3d(0.3, 0.1, 0.5), 0.1, -0.3);
    // Centre inside, nearest face -y at 0.15.
    expect_hand_case(crate, Eigen::Vector3d(0.0, -0.85, 0.0), 0.05, -0.2);
    // Centre at the box centre: nearest face at 0.5.
    expect_hand_case(crate, Eigen::Vector3d::Zero(), 0.1, -0.6);
    // Centre exactly on a face, on an edge, on a corner: penetration is the radius.
    expect_hand_case(crate, Eigen::Vector3d(0.5, 0.2, 0.3), 0.1, -0.1);
    expect_hand_case(crate, Eigen::Vector3d(0.5, -1.0, 0.3), 0.1, -0.1);
    expect_hand_case(crate, Eigen::Vector3d(-0.5, 1.0, 2.0), 0.1, -0.1);
}

TEST(ObstacleDistanceHandCases, CylinderSideCapRim) {
    const Obstacle pillar = make_cylinder(0.4, 1.0);
    // Side: radial distance 0.7 at angle 1 rad, within the axial extent: gap 0.3.
    expect_hand_case(pillar, Eigen::Vector3d(0.7 * std::cos(1.0), 0.7 * std::sin(1.0), 0.2), 0.1,
                     0.2);
    // Cap: over the +z cap, 0.35 above it.
    expect_hand_case(pillar, Eigen::Vector3d(0.1, -0.2, 0.85), 0.15, 0.2);
    // Cap, on the axis below the -z cap.
    expect_hand_case(pillar, Eigen::Vector3d(0.0, 0.0, -1.5), 0.2, 0.8);
    // Rim: radial 0.7 (0.3 out), axial 0.9 (0.4 out): distance 0.5 to the rim circle.
    expect_hand_case(pillar, Eigen::Vector3d(0.0, -0.7, 0.9), 0.2, 0.3);
    expect_hand_case(pillar, Eigen::Vector3d(0.42, 0.56, -0.9), 0.1, 0.4);
}

TEST(ObstacleDistanceHandCases, CylinderPenetration) {
    const Obstacle pillar = make_cylinder(0.4, 1.0);
    // On the axis, 0.2 below the +z cap (0.4 from the barrel): penetration 0.2 + radius.
    expect_hand_case(pillar, Eigen::Vector3d(0.0, 0.0, 0.3), 0.1, -0.3);
    // At the centre: barrel 0.4 away, caps 0.5.
    expect_hand_case(pillar, Eigen::Vector3d::Zero(), 0.1, -0.5);
    // Inside near the barrel: radial gap 0.1, caps 0.5 away.
    expect_hand_case(pillar, Eigen::Vector3d(0.0, 0.3, 0.0), 0.05, -0.15);
    // Outside the barrel by 0.1, radius 0.25: penetration 0.15.
    expect_hand_case(pillar, Eigen::Vector3d(0.3, -0.4, 0.1), 0.25, -0.15);
    // Exactly on the barrel, on a cap, on the rim.
    expect_hand_case(pillar, Eigen::Vector3d(0.24, 0.32, -0.2), 0.1, -0.1);
    expect_hand_case(pillar, Eigen::Vector3d(0.1, 0.1, 0.5), 0.1, -0.1);
    expect_hand_case(pillar, Eigen::Vector3d(-0.4, 0.0, -0.5), 0.1, -0.1);
}

// Random obstacles, poses and spheres, mostly separated, compared with FCL.
struct RandomCaseStats {
    int separated = 0;
    int intersecting = 0;
    double max_separated_error = 0.0;
    double max_penetration_error = 0.0;
};

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    return q.normalized().toRotationMatrix();
}

Obstacle random_obstacle(ObstacleShape shape, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> size(0.02, 1.0);
    std::uniform_real_distribution<double> position(-2.0, 2.0);
    Transform pose;
    pose.rotation = random_rotation(rng);
    pose.translation = Eigen::Vector3d(position(rng), position(rng), position(rng));
    switch (shape) {
        case ObstacleShape::Sphere:
            return make_sphere(size(rng), pose);
        case ObstacleShape::Box:
            return make_box(Eigen::Vector3d(size(rng), size(rng), size(rng)), pose);
        case ObstacleShape::Cylinder:
            return make_cylinder(size(rng), 2.0 * size(rng), pose);
        case ObstacleShape::Plane: {
            Obstacle plane;
            plane.name = "plane";
            plane.shape = ObstacleShape::Plane;
            plane.pose = pose;
            return plane;
        }
    }
    return Obstacle{};
}

RandomCaseStats compare_with_fcl(ObstacleShape shape, int count, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> sphere_radius(0.01, 0.3);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_real_distribution<double> near_surface(-0.05, 0.05);
    RandomCaseStats stats;
    for (int i = 0; i < count; ++i) {
        const Obstacle obstacle = random_obstacle(shape, rng);
        const double radius = sphere_radius(rng);
        // Centre in a cube about 2.5 times the obstacle's extent; one case in five is placed
        // within 5 cm of the touching configuration, to exercise the near-contact regime.
        const double extent =
            std::max({obstacle.radius, obstacle.half_extents.maxCoeff(), 0.5 * obstacle.length}) +
            radius;
        Eigen::Vector3d offset(unit(rng), unit(rng), unit(rng));
        Eigen::Vector3d centre = obstacle.pose.translation + 2.5 * extent * offset;
        if (i % 5 == 0) {
            // Slide the centre along its ray from the obstacle centre to the requested gap.
            const double gap = near_surface(rng);
            const Eigen::Vector3d direction = offset.normalized();
            double low = 0.0;
            double high = 10.0 * extent;
            for (int step = 0; step < 80; ++step) {
                const double mid = 0.5 * (low + high);
                const Eigen::Vector3d trial = obstacle.pose.translation + mid * direction;
                (signed_distance(obstacle, trial, radius) < gap ? low : high) = mid;
            }
            centre = obstacle.pose.translation + low * direction;
        }
        const double ours = signed_distance(obstacle, centre, radius);
        const double fcl_value = fcl_signed_distance(obstacle, centre, radius);
        const bool fcl_collides = fcl_in_collision(obstacle, centre, radius);
        EXPECT_DOUBLE_EQ(signed_distance(make_obstacle_query(obstacle), centre, radius), ours);
        EXPECT_EQ(ours <= 0.0, fcl_collides) << "case " << i << " distance " << ours;
        EXPECT_EQ(ours > 0.0, fcl_value > 0.0) << "case " << i << " distance " << ours;
        const double error = std::abs(ours - fcl_value);
        if (ours > 0.0) {
            ++stats.separated;
            stats.max_separated_error = std::max(stats.max_separated_error, error);
            EXPECT_NEAR(ours, fcl_value, kFclTolerance) << "separated case " << i;
        } else {
            ++stats.intersecting;
            stats.max_penetration_error = std::max(stats.max_penetration_error, error);
            EXPECT_NEAR(ours, fcl_value, kFclTolerance) << "intersecting case " << i;
        }
    }
    return stats;
}

void check_random(ObstacleShape shape, unsigned seed) {
    constexpr int kCount = 10000;
    const RandomCaseStats stats = compare_with_fcl(shape, kCount, seed);
    // "Mostly separated", yet enough intersections for the penetration comparison to mean
    // something.
    EXPECT_GT(stats.separated, kCount * 6 / 10);
    EXPECT_GT(stats.intersecting, kCount / 20);
    ::testing::Test::RecordProperty("separated", stats.separated);
    ::testing::Test::RecordProperty("intersecting", stats.intersecting);
    std::printf("%s: %d separated (max |ours - fcl| %.3g), %d intersecting (max %.3g)\n",
                to_string(shape), stats.separated, stats.max_separated_error, stats.intersecting,
                stats.max_penetration_error);
}

TEST(ObstacleDistanceVersusFcl, RandomSpheres) {
    check_random(ObstacleShape::Sphere, 11);
}
TEST(ObstacleDistanceVersusFcl, RandomBoxes) {
    check_random(ObstacleShape::Box, 12);
}
TEST(ObstacleDistanceVersusFcl, RandomCylinders) {
    check_random(ObstacleShape::Cylinder, 13);
}

// Pins the FCL 0.7 behaviour fcl_distance.cpp relies on or avoids (see fcl_distance.hpp).
TEST(FclBehaviour, PenetrationOnlyWithIndepSolverAndSignedDistance) {
    const fcl::Boxd box(2.0, 2.0, 2.0);
    const fcl::Sphered sphere(0.5);
    fcl::Transform3d sphere_pose = fcl::Transform3d::Identity();
    sphere_pose.translation() << 1.2, 0.0, 0.0;  // 0.3 deep into the +x face
    const fcl::Transform3d box_pose = fcl::Transform3d::Identity();

    fcl::DistanceRequestd unsigned_request;
    fcl::DistanceResultd unsigned_result;
    fcl::distance(&sphere, sphere_pose, &box, box_pose, unsigned_request, unsigned_result);
    EXPECT_EQ(unsigned_result.min_distance, -1.0);  // no depth without enable_signed_distance

    fcl::DistanceRequestd signed_request;
    signed_request.enable_signed_distance = true;
    signed_request.gjk_solver_type = fcl::GST_INDEP;
    fcl::DistanceResultd signed_result;
    fcl::distance(&sphere, sphere_pose, &box, box_pose, signed_request, signed_result);
    EXPECT_NEAR(signed_result.min_distance, -0.3, 1e-15);
}

TEST(FclMinClearance, MatchesBruteForceOverSignedDistance) {
    std::mt19937_64 rng(21);
    std::vector<Obstacle> obstacles;
    for (int i = 0; i < 12; ++i) {
        obstacles.push_back(random_obstacle(static_cast<ObstacleShape>(i % 3), rng));
        obstacles.back().name += std::to_string(i);
    }
    std::uniform_real_distribution<double> position(-3.0, 3.0);
    std::uniform_real_distribution<double> radius(0.02, 0.15);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<WorldSphere> spheres;
        for (int k = 0; k < 30; ++k) {
            spheres.emplace_back(Eigen::Vector3d(position(rng), position(rng), position(rng)),
                                 radius(rng));
        }
        double expected = std::numeric_limits<double>::infinity();
        std::size_t expected_sphere = 0;
        std::size_t expected_obstacle = 0;
        for (std::size_t i = 0; i < spheres.size(); ++i) {
            for (std::size_t j = 0; j < obstacles.size(); ++j) {
                const double d = signed_distance(obstacles[j], spheres[i].first, spheres[i].second);
                if (d < expected) {
                    expected = d;
                    expected_sphere = i;
                    expected_obstacle = j;
                }
            }
        }
        const FclClearance clearance = fcl_min_clearance(spheres, obstacles);
        EXPECT_NEAR(clearance.clearance, expected, kFclTolerance);
        EXPECT_EQ(clearance.sphere_index, expected_sphere);
        EXPECT_EQ(clearance.obstacle_index, expected_obstacle);
    }
}

TEST(FclMinClearance, HandCaseAndEmptyInputs) {
    Transform at_origin;
    std::vector<Obstacle> obstacles = {make_box(Eigen::Vector3d(1.0, 1.0, 1.0), at_origin),
                                       make_sphere(0.5, at_origin)};
    obstacles[1].pose.translation = Eigen::Vector3d(5.0, 0.0, 0.0);
    const std::vector<WorldSphere> spheres = {{Eigen::Vector3d(0.0, 0.0, 3.0), 0.5},
                                              {Eigen::Vector3d(5.0, 1.0, 0.0), 0.25}};
    // Sphere 0 is 1.5 from the box; sphere 1 is 0.25 from the ball.
    const FclClearance clearance = fcl_min_clearance(spheres, obstacles);
    EXPECT_NEAR(clearance.clearance, 0.25, 1e-12);
    EXPECT_EQ(clearance.sphere_index, 1u);
    EXPECT_EQ(clearance.obstacle_index, 1u);

    const FclClearance none = fcl_min_clearance({}, obstacles);
    EXPECT_EQ(none.clearance, std::numeric_limits<double>::infinity());
    EXPECT_EQ(none.sphere_index, FclClearance::kNone);
    EXPECT_EQ(none.obstacle_index, FclClearance::kNone);
    EXPECT_EQ(fcl_min_clearance(spheres, {}).obstacle_index, FclClearance::kNone);
}

// Expects validate_obstacle (and the FCL entry points) to reject the obstacle with a message
// naming the obstacle and the field.
void expect_rejected(const Obstacle& obstacle, const std::string& field) {
    SCOPED_TRACE("field " + field);
    try {
        validate_obstacle(obstacle);
        ADD_FAILURE() << "validate_obstacle accepted an invalid " << field;
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find("'" + obstacle.name + "'"), std::string::npos) << message;
        EXPECT_NE(message.find(field), std::string::npos) << message;
    }
    EXPECT_THROW(make_obstacle_query(obstacle), Error);
    EXPECT_THROW(fcl_signed_distance(obstacle, Eigen::Vector3d::Zero(), 0.1), Error);
    EXPECT_THROW(fcl_min_clearance({{Eigen::Vector3d::Zero(), 0.1}}, {obstacle}), Error);
}

TEST(ObstacleValidation, AcceptsValidObstacles) {
    EXPECT_NO_THROW(validate_obstacle(make_sphere(0.1)));
    EXPECT_NO_THROW(validate_obstacle(make_box(Eigen::Vector3d(0.1, 0.2, 0.3))));
    EXPECT_NO_THROW(validate_obstacle(make_cylinder(0.1, 0.5)));
    // The dimensions a shape does not use are ignored.
    Obstacle box = make_box(Eigen::Vector3d(0.1, 0.2, 0.3));
    box.radius = -1.0;
    EXPECT_NO_THROW(validate_obstacle(box));
}

TEST(ObstacleValidation, RejectsBadDimensions) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (double bad : {0.0, -0.2, nan, inf}) {
        expect_rejected(make_sphere(bad), "radius");
        expect_rejected(make_cylinder(bad, 1.0), "radius");
        expect_rejected(make_cylinder(0.3, bad), "length");
        expect_rejected(make_box(Eigen::Vector3d(bad, 0.2, 0.3)), "half_extents.x");
        expect_rejected(make_box(Eigen::Vector3d(0.1, bad, 0.3)), "half_extents.y");
        expect_rejected(make_box(Eigen::Vector3d(0.1, 0.2, bad)), "half_extents.z");
    }
}

TEST(ObstacleValidation, RejectsBadPoses) {
    Obstacle scaled = make_cylinder(0.1, 0.5);
    scaled.pose.rotation *= 1.001;
    expect_rejected(scaled, "pose.rotation");

    Obstacle sheared = make_box(Eigen::Vector3d(0.1, 0.2, 0.3));
    sheared.pose.rotation(0, 1) += 1e-6;
    expect_rejected(sheared, "pose.rotation");

    Obstacle mirrored = make_box(Eigen::Vector3d(0.1, 0.2, 0.3));
    mirrored.pose.rotation = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
    expect_rejected(mirrored, "pose.rotation");

    Obstacle not_finite_rotation = make_sphere(0.1);
    not_finite_rotation.pose.rotation(2, 2) = std::numeric_limits<double>::quiet_NaN();
    expect_rejected(not_finite_rotation, "pose.rotation");

    Obstacle not_finite_translation = make_sphere(0.1);
    not_finite_translation.pose.translation.y() = std::numeric_limits<double>::infinity();
    expect_rejected(not_finite_translation, "pose.translation");
}

TEST(FclDistance, RejectsBadSpheres) {
    const Obstacle ball = make_sphere(0.5);
    EXPECT_THROW(fcl_signed_distance(ball, Eigen::Vector3d::Zero(), -0.1), Error);
    EXPECT_THROW(fcl_signed_distance(ball, Eigen::Vector3d(std::nan(""), 0.0, 0.0), 0.1), Error);
    EXPECT_THROW(fcl_min_clearance({{Eigen::Vector3d::Zero(), std::nan("")}}, {ball}), Error);
}

}  // namespace
}  // namespace trajswarm
