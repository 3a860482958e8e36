#include "trajswarm/collision/fcl_distance.hpp"

#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include <fcl/fcl.h>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

namespace {

void validate_sphere(const Eigen::Vector3d& centre, double radius, const std::string& what) {
    if (!centre.allFinite()) {
        throw Error(what + ": centre must be finite");
    }
    if (!std::isfinite(radius) || radius < 0.0) {
        std::ostringstream message;
        message << what << ": radius must be finite and >= 0, got " << radius;
        throw Error(message.str());
    }
}

// FCL wants full side lengths for a box and the full length for a cylinder (along local z).
std::unique_ptr<fcl::CollisionGeometryd> make_geometry(const Obstacle& obstacle) {
    switch (obstacle.shape) {
        case ObstacleShape::Sphere:
            return std::make_unique<fcl::Sphered>(obstacle.radius);
        case ObstacleShape::Box:
            return std::make_unique<fcl::Boxd>(2.0 * obstacle.half_extents);
        case ObstacleShape::Cylinder:
            return std::make_unique<fcl::Cylinderd>(obstacle.radius, obstacle.length);
        case ObstacleShape::Plane:
            // The half-space z <= 0 of the obstacle frame.
            return std::make_unique<fcl::Halfspaced>(Eigen::Vector3d::UnitZ(), 0.0);
    }
    throw Error("obstacle '" + obstacle.name + "': unknown shape");
}

fcl::Transform3d to_fcl(const Transform& pose) {
    fcl::Transform3d transform = fcl::Transform3d::Identity();
    transform.linear() = pose.rotation;
    transform.translation() = pose.translation;
    return transform;
}

fcl::Transform3d translation_only(const Eigen::Vector3d& centre) {
    fcl::Transform3d transform = fcl::Transform3d::Identity();
    transform.translation() = centre;
    return transform;
}

// See the header for why GST_INDEP with signed distance, and why min_distance is read rather than
// the return value of fcl::distance.
double signed_distance_fcl(const fcl::CollisionGeometryd& obstacle,
                           const fcl::Transform3d& obstacle_pose, const fcl::Sphered& sphere,
                           const fcl::Transform3d& sphere_pose) {
    if (obstacle.getNodeType() == fcl::GEOM_HALFSPACE) {
        // FCL 0.7 has no sphere/half-space distance primitive (its GJK cannot handle an unbounded
        // shape); the signed distance to a half-space is one dot product, exact by construction.
        const Eigen::Vector3d normal = obstacle_pose.linear().col(2);
        return normal.dot(sphere_pose.translation() - obstacle_pose.translation()) - sphere.radius;
    }
    fcl::DistanceRequestd request;
    request.enable_signed_distance = true;
    request.gjk_solver_type = fcl::GST_INDEP;
    fcl::DistanceResultd result;
    fcl::distance(&sphere, sphere_pose, &obstacle, obstacle_pose, request, result);
    return result.min_distance;
}

}  // namespace

namespace {

std::unique_ptr<fcl::CollisionGeometryd> validated_geometry(const Obstacle& obstacle,
                                                            const Eigen::Vector3d& sphere_centre,
                                                            double sphere_radius) {
    validate_obstacle(obstacle);
    validate_sphere(sphere_centre, sphere_radius, "sphere");
    return make_geometry(obstacle);
}

// The FCL side of one sphere-obstacle query (validates both).
struct FclQuery {
    FclQuery(const Obstacle& obstacle, const Eigen::Vector3d& sphere_centre, double sphere_radius)
        : geometry(validated_geometry(obstacle, sphere_centre, sphere_radius)),
          obstacle_pose(to_fcl(obstacle.pose)),
          sphere(sphere_radius),
          sphere_pose(translation_only(sphere_centre)) {}
    std::unique_ptr<fcl::CollisionGeometryd> geometry;
    fcl::Transform3d obstacle_pose;
    fcl::Sphered sphere;
    fcl::Transform3d sphere_pose;
};

}  // namespace

double fcl_signed_distance(const Obstacle& obstacle, const Eigen::Vector3d& sphere_centre,
                           double sphere_radius) {
    const FclQuery q(obstacle, sphere_centre, sphere_radius);
    return signed_distance_fcl(*q.geometry, q.obstacle_pose, q.sphere, q.sphere_pose);
}

bool fcl_in_collision(const Obstacle& obstacle, const Eigen::Vector3d& sphere_centre,
                      double sphere_radius) {
    const FclQuery q(obstacle, sphere_centre, sphere_radius);
    fcl::CollisionRequestd request;
    request.gjk_solver_type = fcl::GST_INDEP;
    fcl::CollisionResultd result;
    fcl::collide(&q.sphere, q.sphere_pose, q.geometry.get(), q.obstacle_pose, request, result);
    return result.isCollision();
}

FclClearance fcl_min_clearance(const std::vector<WorldSphere>& spheres,
                               const std::vector<Obstacle>& obstacles,
                               const std::vector<unsigned char>* active_pairs) {
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        validate_sphere(spheres[i].first, spheres[i].second, "sphere " + std::to_string(i));
    }
    std::vector<std::unique_ptr<fcl::CollisionGeometryd>> geometries;
    std::vector<fcl::Transform3d> poses;
    geometries.reserve(obstacles.size());
    poses.reserve(obstacles.size());
    for (const Obstacle& obstacle : obstacles) {
        validate_obstacle(obstacle);
        geometries.push_back(make_geometry(obstacle));
        poses.push_back(to_fcl(obstacle.pose));
    }
    FclClearance best;
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const fcl::Sphered sphere(spheres[i].second);
        const fcl::Transform3d sphere_pose = translation_only(spheres[i].first);
        for (std::size_t j = 0; j < obstacles.size(); ++j) {
            if (active_pairs != nullptr && !(*active_pairs)[i * obstacles.size() + j])
                continue;
            const double distance =
                signed_distance_fcl(*geometries[j], poses[j], sphere, sphere_pose);
            if (distance < best.clearance) {
                best.clearance = distance;
                best.sphere_index = i;
                best.obstacle_index = j;
            }
        }
    }
    return best;
}

}  // namespace trajswarm
