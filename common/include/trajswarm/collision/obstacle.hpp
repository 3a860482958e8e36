#pragma once
// Scenario obstacles (spheres, boxes, cylinders with a world pose, and planes: half-spaces such as
// a floor, a wall or a table top) and the exact signed distance
// between a robot collision sphere and an obstacle, used per sample in the cost's hot loop.
//
// Sign convention. For a convex obstacle O and a sphere with centre c and radius r,
//     signed_distance = sdf_O(c) - r,
// where sdf_O(c) is the Euclidean distance from c to the surface of O, positive outside and
// negative inside (inside: minus the distance to the nearest face for a box, minus
// min(radial gap, axial gap) for a cylinder). Because O is convex this is exactly
//   * the gap between the two surfaces when they are separated (> 0), and
//   * minus the penetration depth (the shortest translation of the sphere that separates the
//     two) when they intersect (< 0); 0 means touching.
// FCL's sphere-box/-cylinder/-sphere penetration depths follow the same definition.
// A plane is the half-space below its surface: sdf(c) = n . (c - p0), n the unit outward normal
// and p0 a point of the surface, so a sphere above a floor has distance height - radius.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/spatial/pose.hpp"

namespace trajswarm {

enum class ObstacleShape { Sphere, Box, Cylinder, Plane };

struct Obstacle {
    std::string name;
    ObstacleShape shape = ObstacleShape::Sphere;
    Transform pose;     // world from obstacle frame; the shape is centred on the frame origin
    double radius = 0;  // sphere, cylinder
    Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // box, along the local axes
    double length = 0;  // cylinder: full length along the local z axis, centred
    // Plane: the frame's z axis is the outward normal and its origin a point of the surface; the
    // solid is the half-space z <= 0 of the frame.
    // Links allowed to touch this obstacle (the base standing on the floor): their collision
    // spheres are not checked against it. Names are links of the robot chain, or "tool".
    std::vector<std::string> allowed_links;
};

// The frame of a plane obstacle: z along the unit normal (which must be finite and non-zero;
// throws Error otherwise), origin at `point`.
Transform plane_frame(const Eigen::Vector3d& normal, const Eigen::Vector3d& point);

// "sphere", "box", "cylinder", "plane".
const char* to_string(ObstacleShape shape);

// Throws trajswarm::Error naming the obstacle and the field when a dimension used by the shape is
// not positive and finite, the translation is not finite, or the rotation is not a proper
// orthonormal matrix (|R^T R - I| and |det R - 1| within 1e-9).
void validate_obstacle(const Obstacle& obstacle);

// An obstacle prepared for repeated queries: the inverse pose and the half dimensions are stored so
// a query costs one 3x3 product and a few scalar operations. Plain data, no allocation.
struct ObstacleQuery {
    ObstacleShape shape = ObstacleShape::Sphere;
    Eigen::Matrix3d local_from_world = Eigen::Matrix3d::Identity();  // pose.rotation transposed
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();                // pose.translation
    // Sphere: (radius, 0, 0); box: half extents; cylinder: (radius, half length, 0).
    Eigen::Vector3d half_size = Eigen::Vector3d::Zero();
};

// Validates the obstacle (see validate_obstacle) and prepares it.
ObstacleQuery make_obstacle_query(const Obstacle& obstacle);

// Signed distance of a point, given in the obstacle frame, to the surface of the obstacle (negative
// inside). Exact: closed forms, no iteration and no tolerance; no division, so a point on the
// surface, at the centre or on a cylinder's axis needs no special case.
inline double point_signed_distance_local(ObstacleShape shape, const Eigen::Vector3d& half_size,
                                          const Eigen::Vector3d& point_local) {
    switch (shape) {
        case ObstacleShape::Sphere:
            return point_local.norm() - half_size.x();
        case ObstacleShape::Box: {
            // Per-axis gap to the slab; outside: norm of the positive gaps, inside: the largest
            // (least negative) gap, i.e. minus the distance to the nearest face.
            const Eigen::Vector3d gap = point_local.cwiseAbs() - half_size;
            const double outside = gap.cwiseMax(0.0).norm();
            const double inside = std::min(gap.maxCoeff(), 0.0);
            return outside + inside;
        }
        case ObstacleShape::Cylinder: {
            const double radial_gap =
                std::sqrt(point_local.x() * point_local.x() + point_local.y() * point_local.y()) -
                half_size.x();
            const double axial_gap = std::abs(point_local.z()) - half_size.y();
            const double radial_out = std::max(radial_gap, 0.0);
            const double axial_out = std::max(axial_gap, 0.0);
            const double outside = std::sqrt(radial_out * radial_out + axial_out * axial_out);
            const double inside = std::min(std::max(radial_gap, axial_gap), 0.0);
            return outside + inside;
        }
        case ObstacleShape::Plane:
            return point_local.z();
    }
    return 0.0;  // unreachable: every enumerator is handled above
}

// Signed distance between a world-frame sphere and the obstacle, as defined above.
inline double signed_distance(const ObstacleQuery& obstacle, const Eigen::Vector3d& sphere_centre,
                              double sphere_radius) {
    const Eigen::Vector3d offset = sphere_centre - obstacle.origin;
    if (obstacle.shape == ObstacleShape::Sphere) {
        // Rotation-invariant: skip the product and its rounding.
        return offset.norm() - obstacle.half_size.x() - sphere_radius;
    }
    if (obstacle.shape == ObstacleShape::Plane) {
        // Only the normal (the last row of local_from_world) matters.
        return obstacle.local_from_world.row(2).dot(offset) - sphere_radius;
    }
    return point_signed_distance_local(obstacle.shape, obstacle.half_size,
                                       obstacle.local_from_world * offset) -
           sphere_radius;
}

// Same, straight from an Obstacle (does not validate: validate once when the scenario is loaded).
double signed_distance(const Obstacle& obstacle, const Eigen::Vector3d& sphere_centre,
                       double sphere_radius);

}  // namespace trajswarm
