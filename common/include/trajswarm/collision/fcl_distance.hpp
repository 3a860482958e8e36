#pragma once
// FCL-based sphere-obstacle distances. Certification only (tests and the final dense re-check of a
// trajectory): they allocate and are far slower than signed_distance in obstacle.hpp, which they
// independently confirm. FCL stays out of this header.
//
// What FCL 0.7 does here (read in its headers and measured; the facts this code relies on are
// pinned by tests/unit/test_obstacle_distance.cpp):
//  * enable_signed_distance = false: sphere-sphere/-box/-cylinder go to FCL's closed-form
//    primitive code (detail::sphereSphereDistance, sphereBoxDistance, sphereCylinderDistance) with
//    either solver, so separated distances are exact, but every intersection returns -1.
//  * GST_LIBCCD + enable_signed_distance: FCL has no primitive specialisation for signed
//    distance, so every pair goes through libccd GJK/EPA (distance_tolerance 1e-6): measured
//    errors median ~1e-7..1e-6, max ~2e-3 when separated, max ~1e-6 in penetration.
//    Not usable for a 1e-9 certificate.
//  * GST_INDEP + enable_signed_distance (used here): separated pairs take the same exact primitive
//    code; for intersecting pairs fcl::distance re-runs fcl::collide with contacts, whose
//    primitive code (sphereBoxIntersect, ...) gives the exact penetration depth, and stores
//    -depth in DistanceResult::min_distance. Caveat: the *return value* of fcl::distance is then
//    still the stale -1; only result.min_distance is right, so that is what is read.
// FCL's penetration depth is the one signed_distance documents: the shortest separating
// translation (radius minus centre's signed distance to the surface).
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/collision/obstacle.hpp"

namespace trajswarm {

// A robot collision sphere in the world frame: centre, radius.
using WorldSphere = std::pair<Eigen::Vector3d, double>;

// FCL's signed distance between the obstacle and the sphere (negative: minus the penetration
// depth). Validates the obstacle and the sphere (finite centre, finite radius >= 0); throws Error.
double fcl_signed_distance(const Obstacle& obstacle, const Eigen::Vector3d& sphere_centre,
                           double sphere_radius);

// FCL's boolean collision test (fcl::collide), independent of the distance query. Touching counts
// as a collision.
bool fcl_in_collision(const Obstacle& obstacle, const Eigen::Vector3d& sphere_centre,
                      double sphere_radius);

struct FclClearance {
    static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    // Smallest signed distance over all (sphere, obstacle) pairs; +infinity if there are none.
    double clearance = std::numeric_limits<double>::infinity();
    std::size_t sphere_index = kNone;    // the pair that attains it
    std::size_t obstacle_index = kNone;  // (kNone if there are no pairs)
};

// Minimum clearance of a set of world spheres against a list of obstacles, every pair checked by
// FCL (no broad phase, so no pair can be missed). With active_pairs (sphere-major, spheres x
// obstacles), pairs marked 0 (allowed contacts) are skipped. Validates all inputs first; throws
// Error. Planes: FCL has no sphere/half-space distance, so theirs is the exact closed form.
FclClearance fcl_min_clearance(const std::vector<WorldSphere>& spheres,
                               const std::vector<Obstacle>& obstacles,
                               const std::vector<unsigned char>* active_pairs = nullptr);

}  // namespace trajswarm
