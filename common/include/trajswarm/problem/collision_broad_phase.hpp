#pragma once
// The cost's broad phase (issue 18): lower bounds on the signed distance between the robot's
// collision spheres and the obstacles, from one bounding sphere per body (a run of consecutive
// collision spheres on one link, the tool's apart) and one bound per obstacle, so that the exact
// distances (obstacle.hpp) run only for the pairs that can change the cost. Immutable once built.
//
// Bounds. A body's spheres lie within `radius` of its centre; an obstacle's signed distance
// function f is 1-Lipschitz (convex obstacles, exact inside and outside), so every sphere s of a
// body with world centre C has f(c_s) - r_s >= f(C) - radius. f(C) is bounded from below by
// |C - obstacle centre| - obstacle radius (a bounding sphere; cheap) and, for boxes and
// cylinders, computed exactly when that is not enough. Reach: a body on joint frame i >= 1 stays
// within reach(b) of a point a(b) of axis 1 (fixed in the base): the lengths of the link offsets
// between joints 1 and i (merged where a joint cannot turn them) plus the farthest point of the
// body, so its spheres' distances are >= f(a) - reach(b) in every configuration; a base body does
// not move. An
// obstacle whose static bound is at least the clearance margin for every body it is checked
// against is dropped for the scenario. Every bound is lowered by kSlack (1e-9 m), far above the
// rounding of the quantities compared, so a bound never exceeds the exact distance computed by
// signed_distance for the same configuration.
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/collision/obstacle.hpp"
#include "trajswarm/robot/robot_model.hpp"

namespace trajswarm {

struct CollisionBody {
    int link_index = 0;                                // frame of KinematicsData::frames
    int first_sphere = 0, end_sphere = 0;              // [first, end) of collision_spheres()
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // in the aligned link frame
    double radius = 0;                                 // encloses every sphere of the body
    // Every point of the body stays within `reach` of `anchor`, a point of axis 1 (see above).
    Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
    double reach = std::numeric_limits<double>::infinity();
};

class CollisionBroadPhase {
  public:
    static constexpr double kSlack = 1e-9;  // m

    // active_pairs: sphere-major (spheres x obstacles), 0 where the obstacle allows the sphere's
    // link (see CostModel::active_pairs); a body's spheres share a link, hence their flags.
    CollisionBroadPhase(const RobotModel& robot, const std::vector<ObstacleQuery>& obstacles,
                        const std::vector<unsigned char>& active_pairs, double clearance_margin);

    const std::vector<CollisionBody>& bodies() const { return bodies_; }
    std::size_t num_obstacles() const { return obstacle_radius_.size(); }
    // Whether body b is checked against obstacle o (body-major, bodies x obstacles).
    bool active(std::size_t b, std::size_t o) const {
        return body_active_[b * num_obstacles() + o] != 0;
    }
    // The same flags as one array (body-major), for the cost's inner loop.
    const unsigned char* active_flags() const { return body_active_.data(); }
    // Obstacles some body can come within the margin of (ascending), and the others, by
    // increasing static bound (dropped_bounds(), the smallest over the obstacle's active bodies).
    const std::vector<int>& near_obstacles() const { return near_; }
    const std::vector<int>& dropped_obstacles() const { return dropped_; }
    const std::vector<double>& dropped_bounds() const { return dropped_bounds_; }
    // Smallest static bound over the dropped obstacles and their active bodies (+inf if none):
    // no sphere is ever closer than this to a dropped obstacle.
    double dropped_bound() const { return dropped_bound_; }
    // Static lower bound of body b against obstacle o over every configuration.
    double static_bound(std::size_t b, std::size_t o) const {
        return static_bound_[b * num_obstacles() + o];
    }

    // A lower bound on the signed distance of every sphere of body b to obstacle o when the body's
    // centre is at `centre` (world). The cheap bound is returned as soon as it reaches
    // `enough`; otherwise the exact distance at the centre is used as well.
    double lower_bound(const std::vector<ObstacleQuery>& obstacles, std::size_t b, std::size_t o,
                       const Eigen::Vector3d& centre, double enough) const {
        const ObstacleQuery& q = obstacles[o];
        const double body_radius = bodies_[b].radius + kSlack;
        if (q.shape == ObstacleShape::Plane)
            return q.local_from_world.row(2).dot(centre - q.origin) - body_radius;
        const double coarse = (centre - q.origin).norm() - obstacle_radius_[o] - body_radius;
        if (coarse >= enough || q.shape == ObstacleShape::Sphere)
            return coarse;
        return std::max(coarse, signed_distance(q, centre, 0.0) - body_radius);
    }

  private:
    std::vector<CollisionBody> bodies_;
    std::vector<double> obstacle_radius_;  // bounding sphere about the obstacle's origin
    std::vector<unsigned char> body_active_;
    std::vector<double> static_bound_;
    std::vector<int> near_, dropped_;
    std::vector<double> dropped_bounds_;
    double dropped_bound_ = std::numeric_limits<double>::infinity();
};

}  // namespace trajswarm
