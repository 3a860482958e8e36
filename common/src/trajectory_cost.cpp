#include "trajswarm/trajectory_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajswarm/error.hpp"

namespace trajswarm {

CostModel::CostModel(const Scenario& scenario)
    : scenario_(scenario),
      path_(scenario_.path),
      ik_(scenario_.robot),
      manipulability_(scenario_.robot) {
    if (scenario_.samples < 3) {
        throw Error("cost: at least 3 samples are needed for a rest-to-rest timing, got " +
                    std::to_string(scenario_.samples));
    }
    for (const Obstacle& obstacle : scenario_.obstacles) {
        obstacles_.push_back(make_obstacle_query(obstacle));
    }
    for (const CollisionSphere& sphere : scenario_.robot.collision_spheres()) {
        for (const Obstacle& obstacle : scenario_.obstacles) {
            const auto& allowed = obstacle.allowed_links;
            active_pairs_.push_back(std::find(allowed.begin(), allowed.end(), sphere.link_name) ==
                                    allowed.end());
        }
    }
    for (const JointLimits& l : scenario_.robot.limits()) {
        velocity_limits_.push_back(l.velocity);
        acceleration_limits_.push_back(l.acceleration);
    }
}

CostWorkspace::CostWorkspace(const CostModel& model)
    : curve(model.path().make_curve()),
      kinematics(model.robot()),
      joints(6, model.samples()),
      positions(3, model.samples()),
      orientations(4, model.samples()),
      reachable(static_cast<std::size_t>(model.samples()), 0),
      timing(6, model.samples()),
      sphere_centres(model.robot().collision_spheres().size()),
      previous_sphere_centres(model.robot().collision_spheres().size()),
      pair_distances(model.robot().collision_spheres().size() * model.obstacle_queries().size()),
      previous_pair_distances(pair_distances.size()) {}

// Clearance of every robot sphere to every obstacle at the configuration in `kinematics` (after
// forward_kinematics). Adds the obstacle penalty terms; sets `colliding` on any penetration.
// Leaves the sphere centres and the pair distances (sphere-major) in `centres` / `distances`.
double sample_clearance(const CostModel& model, const KinematicsData& kinematics, double inv_margin,
                        double& obstacle_penalty, bool& colliding, Eigen::Vector3d* centres,
                        double* distances) {
    const RobotModel& robot = model.robot();
    const auto& spheres = robot.collision_spheres();
    const auto& sphere_centres = robot.aligned_sphere_centres();
    const double margin = model.scenario().penalties.clearance_margin;
    const auto& obstacles = model.obstacle_queries();
    const unsigned char* active = model.active_pairs().data();
    double clearance = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < spheres.size(); ++s) {
        const Eigen::Vector3d centre = kinematics.frames[spheres[s].link_index] * sphere_centres[s];
        centres[s] = centre;
        for (std::size_t o = 0; o < obstacles.size(); ++o) {
            if (!active[s * obstacles.size() + o]) {
                // An allowed contact: never a penalty, never the clearance, always certified.
                distances[s * obstacles.size() + o] = std::numeric_limits<double>::infinity();
                continue;
            }
            const double d = signed_distance(obstacles[o], centre, spheres[s].radius);
            distances[s * obstacles.size() + o] = d;
            clearance = std::min(clearance, d);
            if (d < margin) {
                const double r = 1.0 - d * inv_margin;
                obstacle_penalty += r * r;
            }
            colliding |= d < 0;
        }
    }
    return clearance;
}

// Whether some joint, within its limits at three consecutive samples a, b, c, has its extremum
// beyond a limit between a and c, on the parabola through the three (the joint path's local
// shape to second order): a path that grazes a limit between samples is caught by the cost
// instead of only by the export's dense samples.
bool passes_limit_between(const RobotModel& robot, const double* a, const double* b,
                          const double* c) {
    const auto& limits = robot.limits();
    for (int j = 0; j < 6; ++j) {
        const double d1 = c[j] - a[j];
        const double d2 = c[j] - 2.0 * b[j] + a[j];
        // Extremum at offset -d1 / (2 d2) samples from b; inside [a, c] iff |d1| < 2 |d2|.
        if (std::abs(d1) < 2.0 * std::abs(d2)) {
            const double extremum = b[j] - d1 * d1 / (8.0 * d2);
            if (extremum > limits[j].upper || extremum < limits[j].lower)
                return true;
        }
    }
    return false;
}

// Between two samples a sphere moves about the chord between its centres (length L); its signed
// distance f to a convex obstacle is 1-Lipschitz in the centre, so along the chord
// f >= (f_k + f_k+1 - L) / 2. A segment where some pair, clear at both ends, fails
// f_k + f_k+1 > L is "uncertified": the path may tunnel through the obstacle between samples.
// Counts it and adds (v / margin)^2, v = (L - f_k - f_k+1) / 2, to the obstacle criterion.
void sweep_segment(const CostModel& model, const CostWorkspace& ws, double inv_margin,
                   CostBreakdown& out) {
    const std::size_t n_obstacles = model.obstacle_queries().size();
    bool uncertified = false;
    for (std::size_t s = 0; s < ws.sphere_centres.size(); ++s) {
        const double travel = (ws.sphere_centres[s] - ws.previous_sphere_centres[s]).norm();
        for (std::size_t o = 0; o < n_obstacles; ++o) {
            const double before = ws.previous_pair_distances[s * n_obstacles + o];
            const double after = ws.pair_distances[s * n_obstacles + o];
            const double slack = before + after - travel;
            if (before >= 0 && after >= 0 && slack <= 0) {
                uncertified = true;
                const double depth = -0.5 * slack * inv_margin;
                out.obstacle += depth * depth;
            }
        }
    }
    if (uncertified)
        ++out.uncertified_segments;
}

double configuration_clearance(const CostModel& model, const double* q, CostWorkspace& ws) {
    forward_kinematics(model.robot(), q, ws.kinematics);
    double unused_penalty = 0;
    bool unused_colliding = false;
    return sample_clearance(model, ws.kinematics, 1.0 / model.scenario().penalties.clearance_margin,
                            unused_penalty, unused_colliding, ws.sphere_centres.data(),
                            ws.pair_distances.data());
}

CostBreakdown evaluate(const CostModel& model, const double* x, CostWorkspace& ws) {
    const Scenario& sc = model.scenario_;
    const RobotModel& robot = sc.robot;
    const PenaltySettings& pen = sc.penalties;
    const int n = sc.samples;
    const double inv_threshold = 1.0 / pen.manipulability_threshold;
    const double inv_margin = 1.0 / pen.clearance_margin;

    model.path_.build(x, ws.curve);

    CostBreakdown out;
    out.min_clearance = std::numeric_limits<double>::infinity();
    out.min_manipulability = std::numeric_limits<double>::infinity();
    const double* previous = sc.start_joints.data();
    for (int k = 0; k < n; ++k) {
        const double u = static_cast<double>(k) / (n - 1);
        const Eigen::Vector3d p = ws.curve.point(u);
        const Eigen::Quaterniond q = model.path_.orientation_at(u);
        ws.positions.col(k) = p;
        ws.orientations.col(k) << q.w(), q.x(), q.y(), q.z();
        double* qk = ws.joints.col(k).data();
        bool ok = true;
        if (k == 0) {
            // The path starts exactly at the start pose; its configuration is given.
            for (int j = 0; j < 6; ++j)
                qk[j] = sc.start_joints[j];
        } else {
            Transform target;
            target.rotation = q.toRotationMatrix();
            target.translation = p;
            // Continuity by construction: each joint continues from the previous sample and is
            // never re-wrapped by 2*pi to get back inside its range.
            const IkStatus status = model.ik_.solve_continuous(target, previous, sc.branch, qk);
            ok = status == IkStatus::kOk;
            if (!ok) {
                // Hold the previous configuration so the rest of the path stays comparable.
                for (int j = 0; j < 6; ++j)
                    qk[j] = previous[j];
                if (status == IkStatus::kOutsideLimits) {
                    ++out.joint_limit_samples;
                } else {
                    ++out.unreachable_samples;
                }
            }
            if (ok && k >= 2 && ws.reachable[static_cast<std::size_t>(k - 1)] &&
                passes_limit_between(robot, ws.joints.col(k - 2).data(), previous, qk)) {
                // Within limits at the samples, but the joint peaks outside between them.
                ++out.joint_limit_samples;
            }
            for (int j = 0; j < 6; ++j)
                out.joint_distance += std::abs(qk[j] - previous[j]);
            out.cartesian_length += (p - ws.positions.col(k - 1)).norm();
        }
        ws.reachable[static_cast<std::size_t>(k)] = ok ? 1 : 0;
        previous = qk;

        forward_kinematics(robot, qk, ws.kinematics);
        const double m = model.manipulability_(ws.kinematics);
        out.min_manipulability = std::min(out.min_manipulability, m);
        if (m < pen.manipulability_threshold) {
            const double r = 1.0 - m * inv_threshold;
            out.singularity += r * r;
        }

        bool colliding = false;
        out.min_clearance =
            std::min(out.min_clearance,
                     sample_clearance(model, ws.kinematics, inv_margin, out.obstacle, colliding,
                                      ws.sphere_centres.data(), ws.pair_distances.data()));
        if (k > 0)
            sweep_segment(model, ws, inv_margin, out);
        std::swap(ws.sphere_centres, ws.previous_sphere_centres);
        std::swap(ws.pair_distances, ws.previous_pair_distances);
        if (colliding)
            ++out.colliding_samples;
    }

    out.execution_time =
        time_parameterize(ws.joints, model.velocity_limits_.data(),
                          model.acceleration_limits_.data(), ws.timing, kCostAccelerationCheck);
    out.penalty = pen.unreachable * out.unreachable_samples +
                  pen.joint_limit * out.joint_limit_samples +
                  pen.collision * (out.colliding_samples + out.uncertified_segments);
    const CostWeights& w = sc.weights;
    out.total = w.execution_time * out.execution_time + w.joint_distance * out.joint_distance +
                w.cartesian_length * out.cartesian_length + w.singularity * out.singularity +
                w.obstacle * out.obstacle + out.penalty;
    out.feasible = out.unreachable_samples == 0 && out.joint_limit_samples == 0 &&
                   out.colliding_samples == 0 && std::isfinite(out.total);
    return out;
}

CostBreakdown evaluate_checked(const CostModel& model, const std::vector<double>& x,
                               CostWorkspace& workspace) {
    if (static_cast<int>(x.size()) != model.dimension()) {
        throw Error("decision vector: expected " + std::to_string(model.dimension()) +
                    " values, got " + std::to_string(x.size()));
    }
    const auto& lower = model.path().lower_bounds();
    const auto& upper = model.path().upper_bounds();
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!std::isfinite(x[i])) {
            throw Error("decision vector: value " + std::to_string(i) + " is not finite");
        }
        if (x[i] < lower[static_cast<Eigen::Index>(i)] ||
            x[i] > upper[static_cast<Eigen::Index>(i)]) {
            throw Error("decision vector: value " + std::to_string(i) + " (" +
                        std::to_string(x[i]) + ") is outside its bounds [" +
                        std::to_string(lower[static_cast<Eigen::Index>(i)]) + ", " +
                        std::to_string(upper[static_cast<Eigen::Index>(i)]) + "]");
        }
    }
    return evaluate(model, x.data(), workspace);
}

}  // namespace trajswarm
