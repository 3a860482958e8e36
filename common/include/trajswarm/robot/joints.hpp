#pragma once
// The joint vector of the 6-axis arms the closed-form IK accepts, and the cosines and sines of
// its angles (which the IK finds on its way and forward kinematics needs, so they are handed on
// instead of recomputed).
#include <array>

namespace trajswarm {

constexpr int kArmJoints = 6;

using Joints = std::array<double, kArmJoints>;

// Trivially constructible (the solver's scratch of 8 branches is not zeroed on every call);
// value-initialise (JointCosSin{}) for zeros.
struct JointCosSin {
    Joints cos;
    Joints sin;
    // std::cos / std::sin of each joint of q.
    static JointCosSin of(const Joints& q);
};

}  // namespace trajswarm
