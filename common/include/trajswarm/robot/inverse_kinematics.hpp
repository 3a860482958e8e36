#pragma once
// Closed-form inverse kinematics for 6R arms whose axis 1 is perpendicular to axis 2, axis 2 is
// parallel to axis 3, and axes 4, 5, 6 meet at one point (a spherical wrist): the geometry of
// nearly every industrial arm. Every parameter is derived from the chain's geometry at q = 0;
// nothing is specific to one robot. The position of the wrist centre gives q1 (two shoulder
// branches) and q2, q3 (two elbow branches, law of cosines); the wrist orientation gives q4, q5, q6
// (two wrist branches) with the Paden-Kahan subproblems.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/robot/joints.hpp"
#include "trajswarm/robot/robot_model.hpp"
#include "trajswarm/spatial/pose.hpp"

namespace trajswarm {

// A branch: bit 0 shoulder (0 front / 1 back), bit 1 elbow (0 up / 1 down), bit 2 wrist
// (0 noflip: q5 >= 0 in the chain's own sense / 1 flip).
struct IkBranch {
    std::uint8_t bits = 0;
    bool back() const { return bits & 1u; }
    bool elbow_down() const { return bits & 2u; }
    bool wrist_flip() const { return bits & 4u; }
    bool operator==(IkBranch other) const { return bits == other.bits; }
    bool operator!=(IkBranch other) const { return bits != other.bits; }
    std::string to_string() const;  // e.g. "front-up-noflip"
    // Parses "front-up-noflip" style labels; throws Error on anything else.
    static IkBranch from_string(const std::string& label);
};

// Outcome of following a path with solve_continuous.
enum class IkStatus {
    kOk,             // a solution on the branch, every joint within its limits
    kOutsideLimits,  // a solution on the branch exists, but continuing it leaves a joint's range
    kUnreachable,    // no solution on the branch
};

// Not zeroed when default-constructed (the solver's scratch of 8 per call); IkSolution{} for
// zeros.
struct IkSolution {
    Joints joints;
    // The cosines and sines of the joints, as the solver found them (equal to std::cos / std::sin
    // of the joints up to rounding: forward kinematics from them saves six sincos calls).
    JointCosSin trig;
    IkBranch branch;
};

// Result of solve_nearest.
struct IkNearest {
    bool found = false;           // an in-limit solution exists; joints and branch are set
    bool outside_limits = false;  // no in-limit solution, but one outside the limits exists
    Joints joints{};
    IkBranch branch;
};

// Result of solve_continuous; joints and trig are set for kOk and kOutsideLimits.
struct IkContinuation {
    IkStatus status = IkStatus::kUnreachable;
    Joints joints{};
    JointCosSin trig{};
};

// Fixed capacity: 8 branches at most, no allocation.
struct IkSolutionSet {
    std::array<IkSolution, 8> solutions;
    int count = 0;
};

// Geometry derived from the chain (exposed for `trajswarm robot info` and for tests).
struct IkGeometry {
    double shoulder_offset = 0;  // radial distance of axis 2 from axis 1
    double shoulder_height = 0;  // height of axis 2 along axis 1 from the base origin's foot
    double lateral_offset = 0;   // wrist centre's offset along axis 2 (b in OPW)
    double upper_arm = 0;        // axis 2 to axis 3
    double forearm = 0;          // axis 3 to the wrist centre
    double wrist_to_flange = 0;  // wrist centre to the flange origin
};

class InverseKinematics {
  public:
    // Throws Error naming the property a chain lacks (not 6 joints, axes 1/2 not perpendicular,
    // axes 2/3 not parallel, axes 4/5/6 not meeting at one point...).
    explicit InverseKinematics(const RobotModel& model);

    // All in-limit solutions for a flange transform, one per reachable branch; each joint is the
    // 2*pi equivalent within limits nearest 0. Returns the count (0 if unreachable).
    int solve(const Transform& flange, IkSolutionSet& out) const;

    // The solution nearest `reference` (sum of squared joint differences), choosing for each joint
    // the 2*pi equivalent within limits nearest the reference. With `only_branch`, only that
    // branch is considered. Returns false if no in-limit solution exists.
    IkNearest solve_nearest(const Transform& flange, const Joints& reference) const;
    IkNearest solve_nearest(const Transform& flange, const Joints& reference,
                            IkBranch only_branch) const;

    // Path following: the solution on `branch` that continues `previous`. Each joint is the 2*pi
    // equivalent nearest its previous value, |q_j - previous_j| <= pi, and is never re-wrapped to
    // get back inside its range: a path whose joint must pass a limit is kOutsideLimits, not a
    // full turn of the axis between two samples.
    IkContinuation solve_continuous(const Transform& flange, const Joints& previous,
                                    IkBranch branch) const;

    // The branch label of joint vector q (the branch whose solution reproduces q).
    IkBranch branch_of(const double* q) const;

    // Every 2*pi equivalent of a solution within the joint limits (for listing; allocates).
    std::vector<Joints> equivalents(const Joints& joints) const;

    const IkGeometry& geometry() const { return geometry_; }

  private:
    IkNearest nearest(const Transform& flange, const double* reference, int wanted) const;
    // Raw solutions for all 8 branches, angles in (-pi, pi], with a reachability flag.
    // Returns a bitmask of the valid branches; `wanted` masks the branches to compute.
    int solve_raw(const Transform& flange, std::array<IkSolution, 8>& raw, int wanted = 0xFF) const;

    const RobotModel* model_;
    IkGeometry geometry_;
    // Axis 1 frame (base coordinates): origin on axis 1, ez = axis 1, ey = axis 2 at q1 = 0.
    Eigen::Vector3d origin_, ex_, ey_, ez_;
    // Planar geometry in the arm plane at q = 0 (x along ex, z along ez).
    double shoulder_x_ = 0, shoulder_z_ = 0;
    double elbow_angle0_ = 0;          // angle of (elbow - shoulder) at q2 = 0
    double forearm_angle0_ = 0;        // relative angle gamma at q3 = 0
    double axis3_sign_ = 1;            // +1 if axis 3 points like axis 2
    Eigen::Vector3d wrist_in_flange_;  // wrist centre in the flange frame
    // Wrist: axes in the (aligned) frame 3 at q4 = q5 = q6 = 0, and the fixed rotation after.
    Eigen::Vector3d k4_, k5_, k6_;
    Eigen::Matrix3d wrist_rest_;
    // Subproblem constants precomputed from the wrist axes.
    double k4_dot_k5_ = 0, k5_dot_k6_ = 0, k45_cross_sq_ = 1;
    Eigen::Vector3d k45_cross_, k6_off_k5_, k6_normal_;
    bool orthogonal_wrist_ = false;
    double elbow_angle0_cos_ = 1, elbow_angle0_sin_ = 0;
    double forearm_angle0_cos_ = 1, forearm_angle0_sin_ = 0;
};

}  // namespace trajswarm
