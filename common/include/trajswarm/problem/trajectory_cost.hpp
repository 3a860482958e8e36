#pragma once
// The trajectory cost: decision vector x -> NURBS path -> sampled poses -> IK on the start branch
// -> minimum-time parameterisation -> five criteria plus hard-violation penalties. A pure,
// deterministic function of (scenario, x): the model is immutable and shared; each thread owns a
// CostWorkspace, and evaluate() allocates nothing. See docs/cost.md.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/robot/dynamics.hpp"

#include "trajswarm/collision/obstacle.hpp"
#include "trajswarm/path/nurbs.hpp"
#include "trajswarm/path/path_model.hpp"
#include "trajswarm/path/time_parameterization.hpp"
#include "trajswarm/problem/collision_broad_phase.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/robot/inverse_kinematics.hpp"
#include "trajswarm/robot/kinematics.hpp"

namespace trajswarm {

// Where the cost's timing imposes the acceleration limits (see time_parameterization.hpp): at
// segment midpoints, the second-order scheme whose time agrees with a fine timing of the same path.
constexpr AccelerationCheck kCostAccelerationCheck = AccelerationCheck::kAtSegmentMidpoint;

struct CostBreakdown {
    double total = 0;  // weighted sum of the criteria plus penalties
    // The five criteria, unweighted, in their units.
    double execution_time = 0;    // s
    double joint_distance = 0;    // rad, sum over samples and joints of |dq|
    double cartesian_length = 0;  // m, length of the sampled tool path
    double singularity = 0;       // dimensionless, sum of (1 - m/m0)^2 where m < m0
    // dimensionless: sum of (1 - d/margin)^2 where d < margin, plus the sweep term of every
    // uncertified segment (see docs/cost.md)
    double obstacle = 0;
    // Hard violations (counts of samples) and their weighted penalty.
    int unreachable_samples = 0;
    int joint_limit_samples = 0;
    int colliding_samples = 0;
    int uncertified_segments = 0;  // segments between samples not shown clear of obstacles
    double penalty = 0;
    // Diagnostics.
    double min_clearance = 0;       // m, over samples, robot spheres and obstacles (+inf if none)
    double min_manipulability = 0;  // over samples
    bool feasible = false;          // every sample reachable within limits, no collision
    // Torque limits as a feasibility condition (scenario `enforce_torque_limits: true` only):
    // execution_time includes torque_time_scale, the uniform slowing that brings every sample's
    // torque within its limit; a sample where gravity alone exceeds a limit is counted (and
    // penalised like a joint-limit sample). 1 and 0 when the scenario does not enforce them.
    double torque_time_scale = 1;
    int torque_static_samples = 0;
};

class CostWorkspace;

// (body, obstacle) pairs grouped by body: body b's obstacles are obstacle[begin[b] .. begin[b+1]).
struct BodyObstaclePairs {
    std::vector<int> begin, obstacle;
};

// How evaluate() finds the sphere-obstacle pairs that matter. Both give the same results to the
// bit (tests/unit/test_collision_broad_phase.cpp); kExhaustive computes every pair at every
// sample and is kept as the reference for tests.
enum class CollisionSearch { kBroadPhase, kExhaustive };

class CostModel {
  public:
    explicit CostModel(const Scenario& scenario,
                       CollisionSearch search = CollisionSearch::kBroadPhase);
    // The IK solver points into the model's own robot: not copyable or movable.
    CostModel(const CostModel&) = delete;
    CostModel& operator=(const CostModel&) = delete;

    const Scenario& scenario() const { return scenario_; }
    const RobotModel& robot() const { return scenario_.robot; }
    const PathModel& path() const { return path_; }
    const InverseKinematics& ik() const { return ik_; }
    int dimension() const { return path_.dimension(); }
    int samples() const { return scenario_.samples; }
    const std::vector<ObstacleQuery>& obstacle_queries() const { return obstacles_; }
    // 1 for every (robot sphere, obstacle) pair that is checked, 0 where the obstacle allows the
    // sphere's link to touch it; sphere-major (spheres x obstacles).
    const std::vector<unsigned char>& active_pairs() const { return active_pairs_; }
    // The robot's dynamics with the tool's payload when the scenario enforces torque limits,
    // else nullptr.
    const DynamicsModel* torque_dynamics() const {
        return torque_dynamics_ ? &*torque_dynamics_ : nullptr;
    }
    const CollisionBroadPhase& broad_phase() const { return broad_phase_; }
    CollisionSearch collision_search() const { return search_; }

  private:
    friend class CostWorkspace;
    friend CostBreakdown evaluate(const CostModel&, const double*, CostWorkspace&);
    friend CostBreakdown collision_criteria(const CostModel&, CostWorkspace&);
    Scenario scenario_;
    PathModel path_;
    InverseKinematics ik_;
    SphericalWristManipulability manipulability_;
    std::vector<ObstacleQuery> obstacles_;
    std::vector<unsigned char> active_pairs_;
    CollisionSearch search_;
    CollisionBroadPhase broad_phase_;
    std::vector<double> velocity_limits_, acceleration_limits_;
    std::optional<DynamicsModel> torque_dynamics_;
    // Per body b, the obstacles it is checked against are obstacle[begin[b] .. begin[b + 1]):
    // all of them, and those the broad phase keeps (near_obstacles()).
    BodyObstaclePairs all_pairs_, near_pairs_;
    JointCosSin start_trig_;  // of the start joints
    // Per sample k (u = k / (samples - 1)), what depends on u alone: the knot span and basis
    // functions (degree + 1 per sample) and the orientation, as a quaternion and a matrix.
    std::vector<int> sample_spans_;
    std::vector<double> sample_basis_;
    std::vector<Eigen::Quaterniond> sample_orientations_;
    std::vector<Eigen::Matrix3d> sample_rotations_;
};

// Per-thread buffers; after evaluate() they hold the evaluated trajectory (for writing files).
class CostWorkspace {
  public:
    explicit CostWorkspace(const CostModel& model);
    NurbsCurve curve;
    KinematicsData kinematics;
    Eigen::MatrixXd joints;                // 6 x samples
    Eigen::Matrix3Xd positions;            // tool positions, 3 x samples
    Eigen::Matrix4Xd orientations;         // unit quaternions (w, x, y, z), 4 x samples
    std::vector<unsigned char> reachable;  // per sample
    TimeParameterizationWorkspace timing;
    // Collision spheres' centres and sphere-obstacle distances at the current and previous sample.
    std::vector<Eigen::Vector3d> sphere_centres, previous_sphere_centres;
    std::vector<double> pair_distances, previous_pair_distances;
    std::optional<DynamicsData> torque_data;  // when the model has torque_dynamics()
    // Collision pass: every sample's sphere centres (sample-major, spheres per sample) and body
    // centres, and per (body, obstacle) at the current and previous sample: a lower bound on the
    // distances of the body's spheres (the smallest exact one where they were computed), the
    // broad phase's bound on the body's bounding sphere (carried from sample to sample), and
    // whether the exact distances were computed.
    std::vector<Eigen::Vector3d> sample_sphere_centres, sample_body_centres;
    std::vector<double> body_bounds, previous_body_bounds;
    std::vector<double> chain_bounds, previous_chain_bounds;
    std::vector<int> body_computed, previous_body_computed;  // (int: a char store aliases all)
    std::vector<int> obstacle_scratch;
    std::vector<double> segment_travel;  // per segment k - 1 -> k, the largest sphere travel
};

// The cost of x (model.dimension() values; the hot path does not check). Thread safe with one
// workspace per thread; allocates nothing.
CostBreakdown evaluate(const CostModel& model, const double* x, CostWorkspace& workspace);

// The collision criteria (obstacle, min_clearance, colliding_samples, uncertified_segments; the
// rest zero) of the trajectory left in the workspace by the last evaluate(), computed again by
// the same pass: for benchmarks of that phase alone.
CostBreakdown collision_criteria(const CostModel& model, CostWorkspace& workspace);

// Minimum signed clearance (m) between the robot's collision spheres and the obstacles at joint
// configuration q, computed by the same code as evaluate()'s inner loop (+inf without obstacles).
double configuration_clearance(const CostModel& model, const double* q, CostWorkspace& workspace);

// Checked entry point for user-provided vectors: throws Error on wrong length or non-finite values.
CostBreakdown evaluate_checked(const CostModel& model, const std::vector<double>& x,
                               CostWorkspace& workspace);

}  // namespace trajswarm
