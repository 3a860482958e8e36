#include "trajswarm/problem/collision_broad_phase.hpp"

#include <algorithm>
#include <cmath>

namespace trajswarm {

CollisionBroadPhase::CollisionBroadPhase(const RobotModel& robot,
                                         const std::vector<ObstacleQuery>& obstacles,
                                         const std::vector<unsigned char>& active_pairs,
                                         double clearance_margin) {
    const auto& spheres = robot.collision_spheres();
    const auto& local = robot.aligned_sphere_centres();
    const std::size_t n_obstacles = obstacles.size();
    // Bodies: runs of consecutive spheres on the same link (the tool's spheres share the last
    // frame with the last link but not its name, hence not its allowed contacts).
    for (std::size_t s = 0; s < spheres.size(); ++s) {
        if (bodies_.empty() || spheres[s].link_index != bodies_.back().link_index ||
            spheres[s].link_name != spheres[s - 1].link_name) {
            CollisionBody body;
            body.link_index = spheres[s].link_index;
            body.first_sphere = static_cast<int>(s);
            bodies_.push_back(body);
        }
        bodies_.back().end_sphere = static_cast<int>(s) + 1;
    }
    for (CollisionBody& body : bodies_) {
        Eigen::Vector3d lo = local[body.first_sphere], hi = lo;
        for (int s = body.first_sphere; s < body.end_sphere; ++s) {
            lo = lo.cwiseMin(local[s]);
            hi = hi.cwiseMax(local[s]);
        }
        body.centre = 0.5 * (lo + hi);
        for (int s = body.first_sphere; s < body.end_sphere; ++s) {
            body.radius =
                std::max(body.radius, (local[s] - body.centre).norm() + spheres[s].radius);
        }
        if (body.link_index == 0) {
            body.anchor = body.centre;  // the base does not move
            body.reach = body.radius;
            continue;
        }
        // Walk from the body back to joint 1, summing the lengths of the pieces between joints
        // that turn them. A vector along the axis of the joint before it is not turned by that
        // joint, so it joins the previous offset rigidly (a forearm offset along axis 4, say).
        // In frame 1 the part along axis 1 stays fixed: it moves the anchor, and only the part
        // normal to the axis turns with joint 1.
        Eigen::Vector3d w = body.centre;  // in aligned frame j
        double length = body.radius;
        for (int j = body.link_index; j >= 2; --j) {
            const bool along_axis = std::abs(w.x()) <= 1e-12 && std::abs(w.y()) <= 1e-12;
            if (!along_axis) {
                length += w.norm();
                w.setZero();
            } else {
                length += std::abs(w.x()) + std::abs(w.y());
                w.x() = w.y() = 0.0;
            }
            const Transform& origin = robot.aligned_origin(j - 1);
            w = origin.translation + origin.rotation * w;
        }
        const Transform& base = robot.aligned_origin(0);
        body.anchor = base.translation + base.rotation * Eigen::Vector3d(0.0, 0.0, w.z());
        body.reach = length + std::hypot(w.x(), w.y());
    }

    obstacle_radius_.resize(n_obstacles, 0.0);
    for (std::size_t o = 0; o < n_obstacles; ++o) {
        const ObstacleQuery& q = obstacles[o];
        switch (q.shape) {
            case ObstacleShape::Sphere:
                obstacle_radius_[o] = q.half_size.x();
                break;
            case ObstacleShape::Box:
                obstacle_radius_[o] = q.half_size.norm();
                break;
            case ObstacleShape::Cylinder:
                obstacle_radius_[o] = std::hypot(q.half_size.x(), q.half_size.y());
                break;
            case ObstacleShape::Plane:
                obstacle_radius_[o] = std::numeric_limits<double>::infinity();
                break;
        }
    }

    body_active_.assign(bodies_.size() * n_obstacles, 0);
    static_bound_.assign(bodies_.size() * n_obstacles, std::numeric_limits<double>::infinity());
    for (std::size_t o = 0; o < n_obstacles; ++o) {
        bool near = false;
        double bound = std::numeric_limits<double>::infinity();
        for (std::size_t b = 0; b < bodies_.size(); ++b) {
            const CollisionBody& body = bodies_[b];
            const bool is_active =
                active_pairs[static_cast<std::size_t>(body.first_sphere) * n_obstacles + o] != 0;
            body_active_[b * n_obstacles + o] = is_active;
            if (!is_active)
                continue;
            double lb;
            if (body.link_index == 0) {
                lb = lower_bound(obstacles, b, o, body.centre,
                                 -std::numeric_limits<double>::infinity());
            } else {
                lb = signed_distance(obstacles[o], body.anchor, 0.0) - body.reach - kSlack;
            }
            static_bound_[b * n_obstacles + o] = lb;
            bound = std::min(bound, lb);
            near = near || !(lb >= clearance_margin);
        }
        if (near) {
            near_.push_back(static_cast<int>(o));
        } else {
            dropped_.push_back(static_cast<int>(o));
            dropped_bounds_.push_back(bound);
            dropped_bound_ = std::min(dropped_bound_, bound);
        }
    }
    std::vector<std::size_t> order(dropped_.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return dropped_bounds_[a] < dropped_bounds_[b];
    });
    std::vector<int> sorted;
    std::vector<double> sorted_bounds;
    for (const std::size_t i : order) {
        sorted.push_back(dropped_[i]);
        sorted_bounds.push_back(dropped_bounds_[i]);
    }
    dropped_.swap(sorted);
    dropped_bounds_.swap(sorted_bounds);
}

}  // namespace trajswarm
