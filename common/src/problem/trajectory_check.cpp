#include "trajswarm/problem/trajectory_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "trajswarm/problem/torque_time_scale.hpp"
#include "trajswarm/problem/trajectory_export.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm {
namespace {

std::string format(const char* pattern, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
    char buffer[256];
    std::snprintf(buffer, sizeof buffer, pattern, a, b, c, d);
    return buffer;
}

// Angle of the rotation between two unit quaternions.
double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    const Eigen::Quaterniond d = a.conjugate() * b;
    return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

// R_js: an upper bound on the distance of sphere s's centre from joint j's axis in every
// configuration: the norms of the link offsets from joint j's frame to the sphere's link, plus
// the sphere's offset in that link. 0 for joints after the sphere's link (they do not move it).
std::vector<double> travel_radii(const RobotModel& robot) {
    const auto& spheres = robot.collision_spheres();
    const int dof = robot.dof();
    std::vector<double> radii(spheres.size() * static_cast<std::size_t>(dof), 0.0);
    for (std::size_t s = 0; s < spheres.size(); ++s) {
        const int link = spheres[s].link_index;
        for (int j = 1; j <= link; ++j) {
            double r = robot.aligned_sphere_centres()[s].norm();
            for (int i = j + 1; i <= link; ++i)
                r += robot.aligned_origin(i - 1).translation.norm();
            radii[s * dof + (j - 1)] = r;
        }
    }
    return radii;
}

// Closed-form clearances of every active pair at configuration q, sphere-major into distances.
struct ClearanceProbe {
    const CostModel& model;
    KinematicsData kinematics;
    std::vector<double> scratch;

    explicit ClearanceProbe(const CostModel& m)
        : model(m),
          kinematics(m.robot()),
          scratch(m.robot().collision_spheres().size() * m.obstacle_queries().size()) {}

    // Returns the minimum; writes the pair distances (+inf for allowed contacts).
    double at(const double* q, double* distances, int* pair = nullptr) {
        forward_kinematics(model.robot(), q, kinematics);
        const auto& spheres = model.robot().collision_spheres();
        const auto& obstacles = model.obstacle_queries();
        const auto& active = model.active_pairs();
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t s = 0; s < spheres.size(); ++s) {
            const Eigen::Vector3d centre = kinematics.frames[spheres[s].link_index] *
                                           model.robot().aligned_sphere_centres()[s];
            for (std::size_t o = 0; o < obstacles.size(); ++o) {
                const std::size_t index = s * obstacles.size() + o;
                double d = std::numeric_limits<double>::infinity();
                if (active[index])
                    d = signed_distance(obstacles[o], centre, spheres[s].radius);
                distances[index] = d;
                if (d < best) {
                    best = d;
                    if (pair != nullptr)
                        *pair = static_cast<int>(index);
                }
            }
        }
        return best;
    }
};

struct SweptCheck {
    ClearanceProbe& probe;
    const std::vector<double>& radii;
    int dof, n_obstacles, n_spheres, max_depth;
    double min_bound = std::numeric_limits<double>::infinity();
    bool collided = false;

    // Segment between configurations a and b with pair distances fa, fb. Returns true when
    // certified clear.
    bool certify(const double* a, const double* b, const double* fa, const double* fb, int depth) {
        bool clear = true;
        double segment_min = std::numeric_limits<double>::infinity();
        for (int s = 0; s < n_spheres; ++s) {
            double travel = 0.0;
            for (int j = 0; j < dof; ++j)
                travel += std::abs(b[j] - a[j]) * radii[s * dof + j];
            for (int o = 0; o < n_obstacles; ++o) {
                const int index = s * n_obstacles + o;
                const double bound = 0.5 * (fa[index] + fb[index] - travel);
                segment_min = std::min(segment_min, bound);
                clear = clear && bound > 0.0;
            }
        }
        if (clear) {
            min_bound = std::min(min_bound, segment_min);
            return true;
        }
        if (depth >= max_depth) {
            min_bound = std::min(min_bound, segment_min);
            return false;
        }
        std::vector<double> mid(dof), fm(static_cast<std::size_t>(n_spheres) * n_obstacles);
        for (int j = 0; j < dof; ++j)
            mid[j] = 0.5 * (a[j] + b[j]);
        if (probe.at(mid.data(), fm.data()) < 0.0) {
            collided = true;
            min_bound = std::min(min_bound, *std::min_element(fm.begin(), fm.end()));
            return false;
        }
        const bool left = certify(a, mid.data(), fa, fm.data(), depth + 1);
        const bool right = certify(mid.data(), b, fm.data(), fb, depth + 1);
        return left && right;
    }
};

}  // namespace

TrajectoryVerdict check_trajectory(const CostModel& model, const std::vector<TrajectoryRow>& rows,
                                   double rate_hz, bool path_reachable,
                                   const TrajectoryCheckOptions& options) {
    TrajectoryVerdict v;
    v.path_reachable = path_reachable;
    const RobotModel& robot = model.robot();
    const int dof = robot.dof();
    const auto& limits = robot.limits();
    const auto& joint_names = robot.joint_names();
    if (rows.empty()) {
        v.reasons.push_back("the trajectory has no rows");
        return v;
    }
    if (!path_reachable) {
        v.reasons.push_back(
            "the path is not reachable everywhere on the start branch within the joint limits");
    }

    // Limits and continuity.
    const double dt = 1.0 / rate_hz;
    int first_outside = -1, outside_joint = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const TrajectoryRow& row = rows[i];
        bool outside = false;
        for (int j = 0; j < dof; ++j) {
            const double excess = std::max(row.q[j] - limits[j].upper, limits[j].lower - row.q[j]);
            if (!(excess <= options.limit_tolerance)) {
                outside = true;
                if (first_outside < 0) {
                    first_outside = static_cast<int>(i);
                    outside_joint = j;
                }
            }
            v.max_position_limit_excess = std::max(v.max_position_limit_excess, excess);
            v.max_velocity_ratio =
                std::max(v.max_velocity_ratio, std::abs(row.qd[j]) / limits[j].velocity);
            v.max_acceleration_ratio =
                std::max(v.max_acceleration_ratio, std::abs(row.qdd[j]) / limits[j].acceleration);
            if (i > 0) {
                const double step = std::abs(row.q[j] - rows[i - 1].q[j]);
                v.max_step_ratio = std::max(v.max_step_ratio, step / (limits[j].velocity * dt));
            }
        }
        v.rows_outside_position_limits += outside;
    }
    if (first_outside >= 0) {
        const TrajectoryRow& row = rows[static_cast<std::size_t>(first_outside)];
        const JointLimits& l = limits[static_cast<std::size_t>(outside_joint)];
        v.reasons.push_back(
            std::to_string(v.rows_outside_position_limits) +
            " row(s) outside the position limits; " + "first: row " +
            std::to_string(first_outside) + format(" (t = %.3f s), joint ", row.t) +
            joint_names[outside_joint] +
            format(" at %.4f rad, limits [%.4f, %.4f]", row.q[outside_joint], l.lower, l.upper));
    }
    if (!(v.max_velocity_ratio <= 1.0 + options.limit_tolerance)) {
        v.reasons.push_back(
            format("a joint velocity reaches %.4f x its limit", v.max_velocity_ratio));
    }
    if (!(v.max_acceleration_ratio <= 1.0 + options.limit_tolerance)) {
        v.reasons.push_back(
            format("a joint acceleration reaches %.4f x its limit", v.max_acceleration_ratio));
    }
    if (!(v.max_step_ratio <= options.continuity_slack)) {
        v.reasons.push_back(format(
            "the rows jump: a joint moves %.2f x its velocity limit times the row period between "
            "two rows",
            v.max_step_ratio));
    }

    // Imposed poses: start and goal at the ends; each via at its closest point between rows.
    KinematicsData kinematics(robot);
    std::vector<Pose> row_poses(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        forward_kinematics(robot, rows[i].q.data(), kinematics);
        row_poses[i] = Pose::from_transform(kinematics.flange);
    }
    const auto& imposed = model.scenario().imposed;
    for (std::size_t p = 0; p < imposed.size(); ++p) {
        ImposedPoseMatch match;
        match.name = imposed[p].name;
        const Pose& target = imposed[p].pose;
        if (p == 0 || p + 1 == imposed.size()) {
            const std::size_t i = p == 0 ? 0 : rows.size() - 1;
            match.time = rows[i].t;
            match.position_error = (row_poses[i].position - target.position).norm();
            match.orientation_error = rotation_angle(row_poses[i].orientation, target.orientation);
        } else {
            std::size_t nearest = 0;
            double best = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < rows.size(); ++i) {
                const double e = (row_poses[i].position - target.position).norm();
                if (e < best) {
                    best = e;
                    nearest = i;
                }
            }
            match.time = rows[nearest].t;
            match.position_error = best;
            match.orientation_error =
                rotation_angle(row_poses[nearest].orientation, target.orientation);
            // Refine on the straight joint-space segments on either side of the nearest row.
            constexpr int kSteps = 64;
            std::array<double, 6> q{};
            for (int side = -1; side <= 1; side += 2) {
                const long other = static_cast<long>(nearest) + side;
                if (other < 0 || other >= static_cast<long>(rows.size()))
                    continue;
                const TrajectoryRow& a = rows[nearest];
                const TrajectoryRow& b = rows[static_cast<std::size_t>(other)];
                for (int step = 1; step < kSteps; ++step) {
                    const double w = static_cast<double>(step) / kSteps;
                    for (int j = 0; j < dof; ++j)
                        q[j] = (1.0 - w) * a.q[j] + w * b.q[j];
                    forward_kinematics(robot, q.data(), kinematics);
                    const Pose pose = Pose::from_transform(kinematics.flange);
                    const double e = (pose.position - target.position).norm();
                    if (e < match.position_error) {
                        match.position_error = e;
                        match.orientation_error =
                            rotation_angle(pose.orientation, target.orientation);
                        match.time = (1.0 - w) * a.t + w * b.t;
                    }
                }
            }
        }
        if (!(match.position_error <= options.position_tolerance &&
              match.orientation_error <= options.orientation_tolerance)) {
            v.reasons.push_back("the trajectory misses the imposed pose '" + match.name +
                                format("' by %.2f mm and %.4f rad (tolerances %.2f mm, %.4f rad)",
                                       1e3 * match.position_error, match.orientation_error,
                                       1e3 * options.position_tolerance,
                                       options.orientation_tolerance));
        }
        v.imposed.push_back(match);
    }

    // Collision at rows and between them.
    const auto& obstacles = model.obstacle_queries();
    if (!obstacles.empty()) {
        const int n_spheres = static_cast<int>(robot.collision_spheres().size());
        const int n_obstacles = static_cast<int>(obstacles.size());
        const std::size_t pairs = static_cast<std::size_t>(n_spheres) * n_obstacles;
        ClearanceProbe probe(model);
        const std::vector<double> radii = travel_radii(robot);
        SweptCheck swept{probe, radii, dof, n_obstacles, n_spheres, options.max_bisections};
        std::vector<double> previous(pairs), current(pairs);
        for (std::size_t i = 0; i < rows.size(); ++i) {
            int pair = -1;
            const double clearance = probe.at(rows[i].q.data(), current.data(), &pair);
            if (clearance < v.min_row_clearance) {
                v.min_row_clearance = clearance;
                v.clearance_row = static_cast<int>(i);
                if (pair >= 0) {
                    v.clearance_link = robot.collision_spheres()[pair / n_obstacles].link_name;
                    v.clearance_obstacle = model.scenario().obstacles[pair % n_obstacles].name;
                }
            }
            v.colliding_rows += clearance < 0.0;
            if (i > 0 && clearance >= 0.0) {
                swept.collided = false;
                bool certified = true;
                // The cheap bound first; bisect only when it fails.
                const double min_before = swept.min_bound;
                certified = swept.certify(rows[i - 1].q.data(), rows[i].q.data(), previous.data(),
                                          current.data(), swept.max_depth);
                if (!certified) {
                    swept.min_bound = min_before;
                    ++v.bisected_segments;
                    certified = swept.certify(rows[i - 1].q.data(), rows[i].q.data(),
                                              previous.data(), current.data(), 0);
                    if (swept.collided)
                        ++v.colliding_rows;
                    else if (!certified)
                        ++v.uncertified_segments;
                }
            }
            std::swap(previous, current);
        }
        v.min_swept_clearance = std::min(swept.min_bound, v.min_row_clearance);
        if (v.colliding_rows > 0) {
            v.reasons.push_back(
                std::to_string(v.colliding_rows) + " row(s) or points between rows collide" +
                format("; deepest at a row: %.4f m", v.min_row_clearance) + " (link '" +
                v.clearance_link + "', obstacle '" + v.clearance_obstacle + "')");
        }
        if (v.uncertified_segments > 0) {
            v.reasons.push_back(std::to_string(v.uncertified_segments) +
                                " segment(s) between rows could not be shown collision-free");
        }
    }
    // Torques, when the scenario makes them a feasibility condition.
    if (const DynamicsModel* dynamics = model.torque_dynamics()) {
        v.torque_checked = true;
        DynamicsData data(*dynamics);
        const auto& torque_limits = dynamics->torque_limits();
        int first_over = -1, first_static = -1;
        TorqueScaleDemand over, at_static;
        for (std::size_t i = 0; i < rows.size(); ++i) {
            const TorqueScaleDemand d = torque_scale_demand(
                *dynamics, rows[i].q.data(), rows[i].qd.data(), rows[i].qdd.data(), data);
            v.max_torque_ratio = std::max(v.max_torque_ratio, d.peak_ratio);
            if (d.peak_ratio > 1.0 + options.limit_tolerance) {
                ++v.rows_over_torque_limits;
                if (first_over < 0) {
                    first_over = static_cast<int>(i);
                    over = d;
                }
            }
            if (d.static_joint >= 0) {
                ++v.static_torque_rows;
                if (first_static < 0) {
                    first_static = static_cast<int>(i);
                    at_static = d;
                }
            }
        }
        if (first_static >= 0) {
            const int j = at_static.static_joint;
            v.reasons.push_back(
                std::to_string(v.static_torque_rows) +
                " row(s) where gravity alone exceeds a torque limit, no time scaling helps; " +
                "first: row " + std::to_string(first_static) +
                format(" (t = %.3f s), joint ", rows[static_cast<std::size_t>(first_static)].t) +
                joint_names[j] +
                format(" holds %.1f N m at rest, limit %.1f N m", std::abs(at_static.static_torque),
                       torque_limits[static_cast<std::size_t>(j)]));
        } else if (first_over >= 0) {
            const int j = over.peak_joint;
            v.reasons.push_back(
                std::to_string(v.rows_over_torque_limits) +
                " row(s) over the torque limits; first: row " + std::to_string(first_over) +
                format(" (t = %.3f s), joint ", rows[static_cast<std::size_t>(first_over)].t) +
                joint_names[j] +
                format(" at %.4f x its limit of %.1f N m", over.peak_ratio,
                       torque_limits[static_cast<std::size_t>(j)]));
        }
    }
    v.feasible = v.reasons.empty();
    return v;
}

}  // namespace trajswarm
