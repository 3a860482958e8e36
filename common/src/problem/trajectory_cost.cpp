#include "trajswarm/problem/trajectory_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/torque_time_scale.hpp"

namespace trajswarm {

namespace {

std::vector<ObstacleQuery> make_queries(const Scenario& scenario) {
    std::vector<ObstacleQuery> queries;
    for (const Obstacle& obstacle : scenario.obstacles)
        queries.push_back(make_obstacle_query(obstacle));
    return queries;
}

std::vector<unsigned char> make_active_pairs(const Scenario& scenario) {
    std::vector<unsigned char> active;
    for (const CollisionSphere& sphere : scenario.robot.collision_spheres()) {
        for (const Obstacle& obstacle : scenario.obstacles) {
            const auto& allowed = obstacle.allowed_links;
            active.push_back(std::find(allowed.begin(), allowed.end(), sphere.link_name) ==
                             allowed.end());
        }
    }
    return active;
}

// Per body, the obstacles of `obstacles` (ascending) it is checked against.
BodyObstaclePairs make_pairs(const CollisionBroadPhase& broad, const std::vector<int>& obstacles) {
    BodyObstaclePairs pairs;
    pairs.begin.push_back(0);
    for (std::size_t b = 0; b < broad.bodies().size(); ++b) {
        for (const int o : obstacles)
            if (broad.active(b, static_cast<std::size_t>(o)))
                pairs.obstacle.push_back(o);
        pairs.begin.push_back(static_cast<int>(pairs.obstacle.size()));
    }
    return pairs;
}

}  // namespace

CostModel::CostModel(const Scenario& scenario, CollisionSearch search)
    : scenario_(scenario),
      path_(scenario_.path),
      ik_(scenario_.robot),
      manipulability_(scenario_.robot),
      obstacles_(make_queries(scenario_)),
      active_pairs_(make_active_pairs(scenario_)),
      search_(search),
      broad_phase_(scenario_.robot, obstacles_, active_pairs_,
                   scenario_.penalties.clearance_margin) {
    if (scenario_.samples < 3) {
        throw Error("cost: at least 3 samples are needed for a rest-to-rest timing, got " +
                    std::to_string(scenario_.samples));
    }
    std::vector<int> all_obstacles;
    for (std::size_t o = 0; o < obstacles_.size(); ++o)
        all_obstacles.push_back(static_cast<int>(o));
    all_pairs_ = make_pairs(broad_phase_, all_obstacles);
    near_pairs_ = make_pairs(broad_phase_, broad_phase_.near_obstacles());
    for (const JointLimits& l : scenario_.robot.limits()) {
        velocity_limits_.push_back(l.velocity);
        acceleration_limits_.push_back(l.acceleration);
    }
    if (scenario_.enforce_torque_limits)
        torque_dynamics_.emplace(scenario_.robot, tip_payload(scenario_));
    start_trig_ = JointCosSin::of(scenario_.start_joints);
    const NurbsCurve curve = path_.make_curve();
    const int n = scenario_.samples;
    const int stride = curve.degree() + 1;
    sample_basis_.resize(static_cast<std::size_t>(n * stride));
    for (int k = 0; k < n; ++k) {
        const double u = static_cast<double>(k) / (n - 1);
        // As NurbsCurve::point(u) does.
        const double clamped = std::clamp(u, curve.u_min(), curve.u_max());
        sample_spans_.push_back(curve.find_span(clamped));
        curve.basis_functions(sample_spans_.back(), clamped, &sample_basis_[k * stride]);
        sample_orientations_.push_back(path_.orientation_at(u));
        sample_rotations_.push_back(sample_orientations_.back().toRotationMatrix());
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
      previous_pair_distances(pair_distances.size()),
      sample_sphere_centres(model.robot().collision_spheres().size() *
                            static_cast<std::size_t>(model.samples())),
      sample_body_centres(model.broad_phase().bodies().size() *
                          static_cast<std::size_t>(model.samples())),
      body_bounds(model.broad_phase().bodies().size() * model.obstacle_queries().size()),
      previous_body_bounds(body_bounds.size()),
      chain_bounds(body_bounds.size()),
      previous_chain_bounds(body_bounds.size()),
      body_computed(body_bounds.size(), 0),
      previous_body_computed(body_bounds.size(), 0),
      obstacle_scratch(model.obstacle_queries().size()),
      segment_travel(static_cast<std::size_t>(model.samples()), 0.0) {
    if (model.torque_dynamics() != nullptr)
        torque_data.emplace(*model.torque_dynamics());
}

namespace {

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
struct CollisionTotals {
    double obstacle = 0;  // the obstacle criterion (penetration margins and sweep terms)
    double min_clearance = std::numeric_limits<double>::infinity();
    int colliding_samples = 0;
    int uncertified_segments = 0;
    double max_travel = 0;  // largest distance a sphere centre moved between two samples
};

// The collision criteria of the trajectory whose sphere and body centres are in the workspace,
// against the (body, obstacle) pairs of `pairs` (obstacles ascending per body). Terms are added in
// the order of the exhaustive loop (sample; then sphere, obstacle; then the segment's sweep,
// sphere, obstacle), skipping only pairs the broad phase shows to add nothing: at a sample, pairs
// whose bound is at least the margin and the smallest clearance found so far (no penalty, no
// collision, no new minimum); on a segment, pairs whose bounds at both ends already certify it
// (f_k + f_k+1 - L > 0, rounding being monotone; where the exact distances were computed, their
// smallest is the bound). So the totals equal the exhaustive ones to the bit. Computing more
// exact distances than needed never changes them: a pair within the threshold at the previous
// sample skips its bound and goes straight to them.
CollisionTotals collision_pass(const CostModel& model, CostWorkspace& ws,
                               const BodyObstaclePairs& pairs, double inv_margin) {
    const auto& spheres = model.robot().collision_spheres();
    const auto& queries = model.obstacle_queries();
    const CollisionBroadPhase& broad = model.broad_phase();
    const auto& bodies = broad.bodies();
    const bool exhaustive = model.collision_search() == CollisionSearch::kExhaustive;
    const double margin = model.scenario().penalties.clearance_margin;
    const std::size_t n_spheres = spheres.size();
    const std::size_t n_obstacles = queries.size();
    const std::size_t n_bodies = bodies.size();
    const int n = model.samples();
    int* const needed = ws.obstacle_scratch.data();
    const int* const pair_begin = pairs.begin.data();
    const int* const pair_obstacle = pairs.obstacle.data();
    const ObstacleQuery* const query = queries.data();
    const CollisionSphere* const sphere = spheres.data();
    const CollisionBody* const body_list = bodies.data();
    // Bodies move by at most this much more than the computed distance between their centres.
    constexpr double kMoveRounding = 1e-12;
    CollisionTotals out;  // a local (not the return slot) that the flag stores cannot alias
    for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d* centres = &ws.sample_sphere_centres[k * n_spheres];
        const Eigen::Vector3d* body_centres = &ws.sample_body_centres[k * n_bodies];
        const Eigen::Vector3d* previous = k > 0 ? centres - n_spheres : nullptr;
        const Eigen::Vector3d* previous_body_centres = k > 0 ? body_centres - n_bodies : nullptr;
        // Raw pointers, loaded once per sample.
        double* const distances = ws.pair_distances.data();
        double* const previous_distances = ws.previous_pair_distances.data();
        double* const bounds = ws.body_bounds.data();
        const double* const previous_bounds = ws.previous_body_bounds.data();
        int* const computed = ws.body_computed.data();
        int* const previous_computed = ws.previous_body_computed.data();
        double* const chain = ws.chain_bounds.data();
        const double* const previous_chain = ws.previous_chain_bounds.data();
        bool colliding = false;
        bool uncertified = false;
        for (std::size_t b = 0; b < n_bodies; ++b) {
            const CollisionBody& body = body_list[b];
            const double threshold = std::max(margin, out.min_clearance);
            // A bound at the previous sample, less how far the body's centre moved, is still one.
            const double moved =
                k > 0 ? (body_centres[b] - previous_body_centres[b]).norm() + kMoveRounding
                      : std::numeric_limits<double>::infinity();
            int n_needed = 0;
            for (int i = pair_begin[b]; i < pair_begin[b + 1]; ++i) {
                const int o = pair_obstacle[i];
                const std::size_t g = b * n_obstacles + static_cast<std::size_t>(o);
                computed[g] = 0;
                double bound = -std::numeric_limits<double>::infinity();
                if (!exhaustive && !(k > 0 && previous_bounds[g] < threshold)) {
                    // (A pair whose spheres were within the threshold at the previous sample
                    // goes straight to the exact distances: its bound would not spare them.)
                    if (k > 0)
                        bound = previous_chain[g] - moved;
                    if (!(bound >= threshold)) {
                        bound = std::max(bound,
                                         broad.lower_bound(queries, b, static_cast<std::size_t>(o),
                                                           body_centres[b], threshold));
                    }
                }
                chain[g] = bound;
                // Where the exact distances follow, their smallest is the bound of the segments on
                // either side (not carried on: a turning body's spheres move more than its centre).
                bounds[g] = bound < threshold ? std::numeric_limits<double>::infinity() : bound;
                if (bound < threshold) {
                    computed[g] = 1;
                    needed[n_needed++] = o;
                }
            }
            for (int s = body.first_sphere; s < body.end_sphere && n_needed > 0; ++s) {
                const double radius = sphere[s].radius;
                for (int i = 0; i < n_needed; ++i) {
                    const std::size_t o = static_cast<std::size_t>(needed[i]);
                    const double d = signed_distance(query[o], centres[s], radius);
                    distances[s * n_obstacles + o] = d;
                    double& body_bound = bounds[b * n_obstacles + o];
                    body_bound = std::min(body_bound, d);
                    out.min_clearance = std::min(out.min_clearance, d);
                    if (d < margin) {
                        const double r = 1.0 - d * inv_margin;
                        out.obstacle += r * r;
                    }
                    colliding |= d < 0;
                }
            }
        }
        if (k > 0) {
            double segment_travel = 0;
            for (std::size_t b = 0; b < n_bodies; ++b) {
                const CollisionBody& body = body_list[b];
                // One square root per body: sqrt is monotone and correctly rounded, so the
                // root of the largest square is the largest root, to the bit.
                double travel_sq = 0;
                for (int s = body.first_sphere; s < body.end_sphere; ++s)
                    travel_sq = std::max(travel_sq, (centres[s] - previous[s]).squaredNorm());
                const double travel = std::sqrt(travel_sq);
                out.max_travel = std::max(out.max_travel, travel);
                segment_travel = std::max(segment_travel, travel);
                int n_needed = 0;
                for (int i = pair_begin[b]; i < pair_begin[b + 1]; ++i) {
                    const int o = pair_obstacle[i];
                    const std::size_t g = b * n_obstacles + static_cast<std::size_t>(o);
                    if (!exhaustive && previous_bounds[g] + bounds[g] - travel > 0)
                        continue;
                    // The exact distances at both ends, where the sample did not need them.
                    for (int pass = 0; pass < 2; ++pass) {
                        int& done = pass == 0 ? computed[g] : previous_computed[g];
                        if (done)
                            continue;
                        const Eigen::Vector3d* at = pass == 0 ? centres : previous;
                        double* into = pass == 0 ? distances : previous_distances;
                        for (int s = body.first_sphere; s < body.end_sphere; ++s) {
                            into[s * n_obstacles + static_cast<std::size_t>(o)] = signed_distance(
                                query[static_cast<std::size_t>(o)], at[s], sphere[s].radius);
                        }
                        done = 1;
                    }
                    needed[n_needed++] = o;
                }
                for (int s = body.first_sphere; s < body.end_sphere && n_needed > 0; ++s) {
                    // (= norm(), which is the root of squaredNorm())
                    const double sphere_travel =
                        std::sqrt((centres[s] - previous[s]).squaredNorm());
                    for (int i = 0; i < n_needed; ++i) {
                        const std::size_t pair =
                            s * n_obstacles + static_cast<std::size_t>(needed[i]);
                        const double before = previous_distances[pair];
                        const double after = distances[pair];
                        const double slack = before + after - sphere_travel;
                        if (before >= 0 && after >= 0 && slack <= 0) {
                            uncertified = true;
                            const double depth = -0.5 * slack * inv_margin;
                            out.obstacle += depth * depth;
                        }
                    }
                }
            }
            if (uncertified)
                ++out.uncertified_segments;
            ws.segment_travel[static_cast<std::size_t>(k)] = segment_travel;
        }
        std::swap(ws.pair_distances, ws.previous_pair_distances);
        std::swap(ws.body_bounds, ws.previous_body_bounds);
        std::swap(ws.body_computed, ws.previous_body_computed);
        std::swap(ws.chain_bounds, ws.previous_chain_bounds);
        if (colliding)
            ++out.colliding_samples;
    }
    const CollisionTotals result = out;
    return result;
}

// The obstacles the broad phase dropped add no penalty and no collision (their bounds are at
// least the margin). They can still hold the smallest clearance, and a sphere moving farther than
// twice their bound between two samples could leave a segment uncertified. Takes them into
// account in `totals` by increasing bound, stopping where neither can happen any more; returns
// false if one of them adds a sweep term (the caller then runs the pass over all obstacles, so
// that the terms are summed in the exhaustive order).
bool account_for_dropped(const CostModel& model, const CostWorkspace& ws, CollisionTotals& totals) {
    const CollisionBroadPhase& broad = model.broad_phase();
    const auto& queries = model.obstacle_queries();
    const auto& spheres = model.robot().collision_spheres();
    const auto& bodies = broad.bodies();
    const std::size_t n_spheres = spheres.size();
    const std::size_t n_bodies = bodies.size();
    const int n = model.samples();
    const auto& dropped = broad.dropped_obstacles();
    const auto& bounds = broad.dropped_bounds();
    for (std::size_t i = 0; i < dropped.size(); ++i) {
        const double bound = bounds[i];
        const bool may_hold_minimum = bound < totals.min_clearance;
        const bool may_tunnel = !(bound + bound - totals.max_travel > 0);
        if (!may_hold_minimum && !may_tunnel)
            break;  // nor can any obstacle after it: their bounds are larger
        const std::size_t o = static_cast<std::size_t>(dropped[i]);
        if (may_hold_minimum) {
            for (int k = 0; k < n; ++k) {
                const Eigen::Vector3d* centres = &ws.sample_sphere_centres[k * n_spheres];
                const Eigen::Vector3d* body_centres = &ws.sample_body_centres[k * n_bodies];
                for (std::size_t b = 0; b < n_bodies; ++b) {
                    if (!broad.active(b, o) ||
                        broad.lower_bound(queries, b, o, body_centres[b], totals.min_clearance) >=
                            totals.min_clearance) {
                        continue;
                    }
                    for (int s = bodies[b].first_sphere; s < bodies[b].end_sphere; ++s) {
                        totals.min_clearance =
                            std::min(totals.min_clearance,
                                     signed_distance(queries[o], centres[s], spheres[s].radius));
                    }
                }
            }
        }
        if (may_tunnel) {
            for (int k = 1; k < n; ++k) {
                if (bound + bound - ws.segment_travel[static_cast<std::size_t>(k)] > 0)
                    continue;
                const Eigen::Vector3d* centres = &ws.sample_sphere_centres[k * n_spheres];
                const Eigen::Vector3d* previous = centres - n_spheres;
                for (std::size_t b = 0; b < n_bodies; ++b) {
                    if (!broad.active(b, o))
                        continue;
                    for (int s = bodies[b].first_sphere; s < bodies[b].end_sphere; ++s) {
                        const double before =
                            signed_distance(queries[o], previous[s], spheres[s].radius);
                        const double after =
                            signed_distance(queries[o], centres[s], spheres[s].radius);
                        const double slack = before + after - (centres[s] - previous[s]).norm();
                        if (before >= 0 && after >= 0 && slack <= 0)
                            return false;
                    }
                }
            }
        }
    }
    return true;
}

}  // namespace

double configuration_clearance(const CostModel& model, const double* q, CostWorkspace& ws) {
    forward_kinematics(model.robot(), q, ws.kinematics);
    double unused_penalty = 0;
    bool unused_colliding = false;
    return sample_clearance(model, ws.kinematics, 1.0 / model.scenario().penalties.clearance_margin,
                            unused_penalty, unused_colliding, ws.sphere_centres.data(),
                            ws.pair_distances.data());
}

CostBreakdown collision_criteria(const CostModel& model, CostWorkspace& ws) {
    CostBreakdown out;
    out.min_clearance = std::numeric_limits<double>::infinity();
    if (!model.obstacles_.empty()) {
        const double inv_margin = 1.0 / model.scenario_.penalties.clearance_margin;
        const CollisionBroadPhase& broad = model.broad_phase_;
        const bool exhaustive = model.search_ == CollisionSearch::kExhaustive;
        CollisionTotals totals = collision_pass(
            model, ws, exhaustive ? model.all_pairs_ : model.near_pairs_, inv_margin);
        if (!exhaustive && !broad.dropped_obstacles().empty() &&
            !account_for_dropped(model, ws, totals)) {
            totals = collision_pass(model, ws, model.all_pairs_, inv_margin);
        }
        out.obstacle = totals.obstacle;
        out.min_clearance = totals.min_clearance;
        out.colliding_samples = totals.colliding_samples;
        out.uncertified_segments = totals.uncertified_segments;
    }
    return out;
}

CostBreakdown evaluate(const CostModel& model, const double* x, CostWorkspace& ws) {
    const Scenario& sc = model.scenario_;
    const RobotModel& robot = sc.robot;
    const PenaltySettings& pen = sc.penalties;
    const int n = sc.samples;
    const double inv_threshold = 1.0 / pen.manipulability_threshold;
    const auto& spheres = robot.collision_spheres();
    const auto& sphere_centres = robot.aligned_sphere_centres();
    const auto& bodies = model.broad_phase_.bodies();
    const std::size_t n_spheres = spheres.size();
    const std::size_t n_bodies = bodies.size();

    model.path_.build(x, ws.curve);
    const int basis_stride = ws.curve.degree() + 1;

    CostBreakdown out;
    out.min_clearance = std::numeric_limits<double>::infinity();
    out.min_manipulability = std::numeric_limits<double>::infinity();
    // The previous sample's joints and their cosines and sines (forward kinematics takes the
    // IK's, so it calls no sincos).
    Joints previous = sc.start_joints;
    JointCosSin trig = model.start_trig_;
    for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d p = ws.curve.point_from_basis(model.sample_spans_[k],
                                                            &model.sample_basis_[k * basis_stride]);
        const Eigen::Quaterniond& q = model.sample_orientations_[k];
        ws.positions.col(k) = p;
        ws.orientations.col(k) << q.w(), q.x(), q.y(), q.z();
        double* qk = ws.joints.col(k).data();
        bool ok = true;
        if (k == 0) {
            // The path starts exactly at the start pose; its configuration is given.
            for (int j = 0; j < kArmJoints; ++j)
                qk[j] = sc.start_joints[j];
        } else {
            Transform target;
            target.rotation = model.sample_rotations_[k];
            target.translation = p;
            // Continuity by construction: each joint continues from the previous sample and is
            // never re-wrapped by 2*pi to get back inside its range.
            const IkContinuation ik = model.ik_.solve_continuous(target, previous, sc.branch);
            ok = ik.status == IkStatus::kOk;
            if (ok) {
                for (int j = 0; j < kArmJoints; ++j)
                    qk[j] = ik.joints[j];
                trig = ik.trig;
            } else {
                // Hold the previous configuration (and its trig) so the rest of the path stays
                // comparable.
                for (int j = 0; j < kArmJoints; ++j)
                    qk[j] = previous[j];
                if (ik.status == IkStatus::kOutsideLimits) {
                    ++out.joint_limit_samples;
                } else {
                    ++out.unreachable_samples;
                }
            }
            if (ok && k >= 2 && ws.reachable[static_cast<std::size_t>(k - 1)] &&
                passes_limit_between(robot, ws.joints.col(k - 2).data(), previous.data(), qk)) {
                // Within limits at the samples, but the joint peaks outside between them.
                ++out.joint_limit_samples;
            }
            for (int j = 0; j < kArmJoints; ++j)
                out.joint_distance += std::abs(qk[j] - previous[j]);
            out.cartesian_length += (p - ws.positions.col(k - 1)).norm();
        }
        ws.reachable[static_cast<std::size_t>(k)] = ok ? 1 : 0;
        for (int j = 0; j < kArmJoints; ++j)
            previous[j] = qk[j];

        forward_kinematics_frames(robot, trig, ws.kinematics);
        const double m = model.manipulability_(ws.kinematics);
        out.min_manipulability = std::min(out.min_manipulability, m);
        if (m < pen.manipulability_threshold) {
            const double r = 1.0 - m * inv_threshold;
            out.singularity += r * r;
        }

        if (model.obstacles_.empty())
            continue;
        // Sphere and body centres for the collision pass.
        const auto& frames = ws.kinematics.frames;
        Eigen::Vector3d* centres =
            &ws.sample_sphere_centres[static_cast<std::size_t>(k) * n_spheres];
        for (std::size_t s = 0; s < n_spheres; ++s)
            centres[s] = frames[spheres[s].link_index] * sphere_centres[s];
        Eigen::Vector3d* body_centres =
            &ws.sample_body_centres[static_cast<std::size_t>(k) * n_bodies];
        for (std::size_t b = 0; b < n_bodies; ++b) {
            // A body of one sphere is centred on it (0.5 (c + c) = c exactly): the same point.
            const CollisionBody& body = bodies[b];
            body_centres[b] = body.end_sphere - body.first_sphere == 1
                                  ? centres[body.first_sphere]
                                  : frames[body.link_index] * body.centre;
        }
    }

    const CostBreakdown collision = collision_criteria(model, ws);
    out.obstacle = collision.obstacle;
    out.min_clearance = collision.min_clearance;
    out.colliding_samples = collision.colliding_samples;
    out.uncertified_segments = collision.uncertified_segments;

    out.execution_time =
        time_parameterize(ws.joints, model.velocity_limits_.data(),
                          model.acceleration_limits_.data(), ws.timing, kCostAccelerationCheck);
    out.penalty = pen.unreachable * out.unreachable_samples +
                  pen.joint_limit * out.joint_limit_samples +
                  pen.collision * (out.colliding_samples + out.uncertified_segments);
    // Torque limits (torque_time_scale.hpp), only in scenarios that enforce them: the other
    // scenarios' costs are untouched, bit for bit.
    if (model.torque_dynamics_ && std::isfinite(out.execution_time)) {
        const PathTorqueScale torque =
            path_torque_scale(*model.torque_dynamics_, ws.timing, *ws.torque_data);
        out.torque_time_scale = torque.time_scale;
        out.torque_static_samples = torque.static_samples;
        out.execution_time *= torque.time_scale;
        out.penalty += pen.joint_limit * torque.static_samples;
    }
    const CostWeights& w = sc.weights;
    out.total = w.execution_time * out.execution_time + w.joint_distance * out.joint_distance +
                w.cartesian_length * out.cartesian_length + w.singularity * out.singularity +
                w.obstacle * out.obstacle + out.penalty;
    out.feasible = out.unreachable_samples == 0 && out.joint_limit_samples == 0 &&
                   out.colliding_samples == 0 && out.torque_static_samples == 0 &&
                   std::isfinite(out.total);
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
