#include "trajswarm/collision/obstacle.hpp"

#include <cmath>
#include <sstream>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

namespace {

// Loose enough for rotations read from text files with ~10 digits, tight enough to reject a
// scaled or sheared matrix that would silently distort distances.
constexpr double kRotationTolerance = 1e-9;

[[noreturn]] void fail(const Obstacle& obstacle, const std::string& field,
                       const std::string& problem) {
    std::ostringstream message;
    message << "obstacle '" << obstacle.name << "' (" << to_string(obstacle.shape) << "): " << field
            << " " << problem;
    throw Error(message.str());
}

void require_positive(const Obstacle& obstacle, const std::string& field, double value) {
    if (!std::isfinite(value) || !(value > 0.0)) {
        std::ostringstream problem;
        problem << "must be positive and finite, got " << value;
        fail(obstacle, field, problem.str());
    }
}

ObstacleQuery prepare_query(const Obstacle& obstacle) {
    ObstacleQuery query;
    query.shape = obstacle.shape;
    query.local_from_world = obstacle.pose.rotation.transpose();
    query.origin = obstacle.pose.translation;
    switch (obstacle.shape) {
        case ObstacleShape::Sphere:
            query.half_size = Eigen::Vector3d(obstacle.radius, 0.0, 0.0);
            break;
        case ObstacleShape::Box:
            query.half_size = obstacle.half_extents;
            break;
        case ObstacleShape::Cylinder:
            query.half_size = Eigen::Vector3d(obstacle.radius, 0.5 * obstacle.length, 0.0);
            break;
        case ObstacleShape::Plane:
            query.half_size = Eigen::Vector3d::Zero();
            break;
    }
    return query;
}

}  // namespace

const char* to_string(ObstacleShape shape) {
    switch (shape) {
        case ObstacleShape::Sphere:
            return "sphere";
        case ObstacleShape::Box:
            return "box";
        case ObstacleShape::Cylinder:
            return "cylinder";
        case ObstacleShape::Plane:
            return "plane";
    }
    return "unknown shape";
}

void validate_obstacle(const Obstacle& obstacle) {
    switch (obstacle.shape) {
        case ObstacleShape::Sphere:
            require_positive(obstacle, "radius", obstacle.radius);
            break;
        case ObstacleShape::Box:
            require_positive(obstacle, "half_extents.x", obstacle.half_extents.x());
            require_positive(obstacle, "half_extents.y", obstacle.half_extents.y());
            require_positive(obstacle, "half_extents.z", obstacle.half_extents.z());
            break;
        case ObstacleShape::Cylinder:
            require_positive(obstacle, "radius", obstacle.radius);
            require_positive(obstacle, "length", obstacle.length);
            break;
        case ObstacleShape::Plane:
            break;  // the normal is the rotation's z axis, checked below
        default:
            fail(obstacle, "shape", "is not sphere, box, cylinder or plane");
    }
    if (!obstacle.pose.translation.allFinite()) {
        fail(obstacle, "pose.translation", "must be finite");
    }
    const Eigen::Matrix3d& rotation = obstacle.pose.rotation;
    if (!rotation.allFinite()) {
        fail(obstacle, "pose.rotation", "must be finite");
    }
    const double orthogonality_error =
        (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (orthogonality_error > kRotationTolerance) {
        std::ostringstream problem;
        problem << "is not orthonormal (max |R^T R - I| = " << orthogonality_error << ")";
        fail(obstacle, "pose.rotation", problem.str());
    }
    if (std::abs(rotation.determinant() - 1.0) > kRotationTolerance) {
        fail(obstacle, "pose.rotation", "is a reflection, not a rotation (det R = -1)");
    }
}

Transform plane_frame(const Eigen::Vector3d& normal, const Eigen::Vector3d& point) {
    const double length = normal.norm();
    if (!normal.allFinite() || !(length > 1e-12)) {
        throw Error("plane normal must be finite and non-zero");
    }
    if (!point.allFinite()) {
        throw Error("plane point must be finite");
    }
    const Eigen::Vector3d z = normal / length;
    // Any unit vector not parallel to z gives the rest of a right-handed frame.
    const Eigen::Vector3d helper =
        std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d x = helper.cross(z).normalized();
    Transform frame;
    frame.rotation.col(0) = x;
    frame.rotation.col(1) = z.cross(x);
    frame.rotation.col(2) = z;
    frame.translation = point;
    return frame;
}

ObstacleQuery make_obstacle_query(const Obstacle& obstacle) {
    validate_obstacle(obstacle);
    return prepare_query(obstacle);
}

double signed_distance(const Obstacle& obstacle, const Eigen::Vector3d& sphere_centre,
                       double sphere_radius) {
    return signed_distance(prepare_query(obstacle), sphere_centre, sphere_radius);
}

}  // namespace trajswarm
