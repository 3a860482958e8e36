// Closed-form IK: round trips on 100,000 random configurations, singular configurations, branch
// selection, refusal of chains without a closed form.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/robot/inverse_kinematics.hpp"
#include "trajswarm/robot/kinematics.hpp"

using namespace trajswarm;

namespace {

struct PoseError {
    double position = 0;
    double rotation = 0;
};

PoseError pose_error(const RobotModel& model, KinematicsData& data, const double* q,
                     const Transform& target) {
    forward_kinematics(model, q, data);
    return {(data.flange.translation - target.translation).norm(),
            rotation_angle_between(data.flange.rotation, target.rotation)};
}

// Joint difference, modulo 2*pi on joints whose range exceeds a full turn.
double joint_distance(const RobotModel& model, const double* a, const double* b) {
    double worst = 0;
    for (int j = 0; j < 6; ++j) {
        double d = a[j] - b[j];
        const auto& l = model.limits()[j];
        if (l.upper - l.lower > 2 * M_PI)
            d = std::remainder(d, 2 * M_PI);
        worst = std::max(worst, std::abs(d));
    }
    return worst;
}

}  // namespace

TEST(InverseKinematics, DerivedGeometryMatchesTheDhTable) {
    const RobotModel model = test::load_kr15();
    InverseKinematics ik(model);
    EXPECT_NEAR(ik.geometry().shoulder_offset, 0.30, 1e-12);
    EXPECT_NEAR(ik.geometry().shoulder_height, 0.675, 1e-12);
    EXPECT_NEAR(ik.geometry().lateral_offset, 0.0, 1e-12);
    EXPECT_NEAR(ik.geometry().upper_arm, 0.65, 1e-12);
    EXPECT_NEAR(ik.geometry().forearm, std::hypot(0.15, 0.60), 1e-12);
    EXPECT_NEAR(ik.geometry().wrist_to_flange, 0.14, 1e-12);
}

TEST(InverseKinematics, RoundTripOn100000RandomConfigurations) {
    const RobotModel model = test::load_kr15();
    InverseKinematics ik(model);
    KinematicsData data(model), check(model);
    IkSolutionSet set;
    std::mt19937_64 rng(424242);
    double worst_position = 0, worst_rotation = 0, worst_recovery = 0;
    int total_solutions = 0;
    for (int n = 0; n < 100000; ++n) {
        auto q = test::random_in_limits(model, rng);
        forward_kinematics(model, q.data(), data);
        const Transform target = data.flange;
        ASSERT_GT(ik.solve(target, set), 0) << "no solution for sample " << n;
        double best = 1e9;
        for (int s = 0; s < set.count; ++s) {
            const double* sq = set.solutions[s].joints.data();
            ASSERT_TRUE(model.within_limits(sq)) << "solution out of limits";
            PoseError e = pose_error(model, check, sq, target);
            worst_position = std::max(worst_position, e.position);
            worst_rotation = std::max(worst_rotation, e.rotation);
            best = std::min(best, joint_distance(model, sq, q.data()));
        }
        total_solutions += set.count;
        worst_recovery = std::max(worst_recovery, best);
        ASSERT_LT(best, 1e-6) << "original configuration not among the solutions, sample " << n;
        // The labelled branch of q reproduces q.
        IkBranch branch = ik.branch_of(q.data());
        const IkNearest nearest = ik.solve_nearest(target, q, branch);
        ASSERT_TRUE(nearest.found);
        ASSERT_LT(joint_distance(model, nearest.joints.data(), q.data()), 1e-6);
    }
    EXPECT_LT(worst_position, 1e-9);
    EXPECT_LT(worst_rotation, 1e-9);
    RecordProperty("worst_position_m", std::to_string(worst_position));
    RecordProperty("mean_solutions", std::to_string(total_solutions / 100000.0));
    std::printf(
        "worst position %.3g m, rotation %.3g rad, recovery %.3g rad, %.2f solutions/pose\n",
        worst_position, worst_rotation, worst_recovery, total_solutions / 100000.0);
}

TEST(InverseKinematics, SingularConfigurationsGiveFiniteValidSolutions) {
    const RobotModel model = test::load_kr15();
    InverseKinematics ik(model);
    KinematicsData data(model), check(model);
    IkSolutionSet set;
    std::vector<std::array<double, 6>> singular = {
        {0.3, -1.0, 0.4, 0.7, 0.0, -0.2},  // q5 = 0: axes 4 and 6 aligned
        {0.0, -1.2, 0.1, 0.0, 0.0, 0.0},   // q5 = 0 again, q4 = q6 = 0
    };
    // Stretched elbow: wrist centre as far from the shoulder as it goes (gamma = 0).
    {
        const double gamma0 = std::atan2(-0.60, 0.15);  // forearm direction at q3 = 0
        singular.push_back({0.2, -0.5, gamma0, 0.3, 0.8, 0.1});
    }
    // Wrist centre on axis 1: find q2, q3 by bisection on the wrist centre's radial distance.
    {
        double lo = -2.6, hi = 0.6;
        auto radial = [&](double q2) {
            std::array<double, 6> q{0.4, q2, -2.6, 0.5, 0.7, 0.2};
            forward_kinematics(model, q.data(), data);
            const Eigen::Vector3d w = data.frames[5].translation;
            return w.x();
        };
        const double f_lo = radial(lo);
        for (int it = 0; it < 200; ++it) {
            const double mid = 0.5 * (lo + hi);
            if ((radial(mid) > 0) == (f_lo > 0))
                lo = mid;
            else
                hi = mid;
        }
        std::array<double, 6> q{0.4, 0.5 * (lo + hi), -2.6, 0.5, 0.7, 0.2};
        forward_kinematics(model, q.data(), data);
        ASSERT_LT(data.frames[5].translation.head<2>().norm(), 1e-9)
            << "setup: wrist not on axis 1";
        singular.push_back(q);
    }
    for (const auto& q : singular) {
        ASSERT_TRUE(model.within_limits(q.data()));
        forward_kinematics(model, q.data(), data);
        compute_jacobian(model, data);
        EXPECT_TRUE(std::isfinite(manipulability(data)));
        EXPECT_LT(manipulability(data), 1e-6) << "configuration is not singular";
        const Transform target = data.flange;
        ASSERT_GT(ik.solve(target, set), 0);
        for (int s = 0; s < set.count; ++s) {
            for (double v : set.solutions[s].joints)
                ASSERT_TRUE(std::isfinite(v));
            PoseError e = pose_error(model, check, set.solutions[s].joints.data(), target);
            EXPECT_LT(e.position, 1e-9);
            EXPECT_LT(e.rotation, 1e-8);
        }
        const IkNearest nearest = ik.solve_nearest(target, q);
        ASSERT_TRUE(nearest.found);
        PoseError e = pose_error(model, check, nearest.joints.data(), target);
        EXPECT_LT(e.position, 1e-9);
    }
}

TEST(InverseKinematics, UnreachablePoseHasNoSolution) {
    const RobotModel model = test::load_kr15();
    InverseKinematics ik(model);
    IkSolutionSet set;
    Transform far;
    far.translation = Eigen::Vector3d(3.0, 0.0, 1.0);
    EXPECT_EQ(ik.solve(far, set), 0);
    const IkNearest none = ik.solve_nearest(far, Joints{});
    EXPECT_FALSE(none.found);
    EXPECT_FALSE(none.outside_limits);
}

TEST(InverseKinematics, EightBranchesWithDistinctLabelsForAGenericPose) {
    const RobotModel model = test::load_kr15();
    InverseKinematics ik(model);
    // With the limits widened, a generic pose near the base has all 8 branches.
    std::string urdf;
    {
        std::ifstream in(test::deploy_path("robots/kr15/kr15.urdf"));
        std::stringstream ss;
        ss << in.rdbuf();
        urdf = ss.str();
    }
    for (const char* from :
         {"-2.705260340591211", "0.6108652381980153", "-3.839724354387525", "1.1170107212763709",
          "-2.2689280275926285\"", "2.2689280275926285\""}) {
        const std::string f(from);
        const bool quoted = f.back() == '"';
        const std::string value = quoted ? f.substr(0, f.size() - 1) : f;
        const std::string repl = value[0] == '-' ? "-6.2" : "6.2";
        auto pos = urdf.find("\"" + value + "\"");
        ASSERT_NE(pos, std::string::npos) << value;
        urdf.replace(pos + 1, value.size(), repl);
    }
    const RobotModel wide = RobotModel::from_urdf_string(urdf);
    InverseKinematics wide_ik(wide);
    KinematicsData data(wide);
    const double q[6] = {0.3, -1.7, -2.2, 0.4, 0.9, -0.6};
    forward_kinematics(wide, q, data);
    IkSolutionSet set;
    ASSERT_EQ(wide_ik.solve(data.flange, set), 8);
    std::set<int> labels;
    for (int s = 0; s < set.count; ++s)
        labels.insert(set.solutions[s].branch.bits);
    EXPECT_EQ(labels.size(), 8u);
    // Labels mean what they say: the wrist flip has q5 < 0 for this wrist; back solutions face
    // away.
    for (int s = 0; s < set.count; ++s) {
        const auto& sol = set.solutions[s];
        EXPECT_EQ(sol.branch.wrist_flip(), std::remainder(sol.joints[4], 2 * M_PI) < 0);
        EXPECT_EQ(IkBranch::from_string(sol.branch.to_string()), sol.branch);
    }
    EXPECT_THROW(IkBranch::from_string("sideways"), Error);
}

TEST(InverseKinematics, RefusesChainsWithoutClosedForm) {
    // Move joint 5 off the wrist centre: axes 4, 5, 6 no longer meet.
    std::string urdf;
    {
        std::ifstream in(test::deploy_path("robots/kr15/kr15.urdf"));
        std::stringstream ss;
        ss << in.rdbuf();
        urdf = ss.str();
    }
    const std::string from =
        "<origin xyz=\"0 0 0\" rpy=\"1.5707963267948966 0 0\"/><axis xyz=\"0 0 1\"/>";
    auto pos = urdf.find(from);
    ASSERT_NE(pos, std::string::npos);
    urdf.replace(pos, from.size(),
                 "<origin xyz=\"0.05 0 0\" rpy=\"1.5707963267948966 0 0\"/><axis xyz=\"0 0 1\"/>");
    const RobotModel offset = RobotModel::from_urdf_string(urdf);
    try {
        InverseKinematics ik(offset);
        FAIL() << "accepted a non-spherical wrist";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("spherical wrist"), std::string::npos) << e.what();
    }
}

// The cosines and sines the solver hands on agree with those of its joints up to rounding, and the
// frames forward kinematics builds from them with the frames from the joints; solve_nearest on
// the branch and solve_continuous, both from the joints themselves, give the very same joints.
TEST(InverseKinematics, HandsOnTheCosinesAndSinesOfItsJoints) {
    const RobotModel model = test::load_kr15();
    InverseKinematics ik(model);
    KinematicsData data(model), from_q(model), from_trig(model);
    std::mt19937_64 rng(1818);
    double worst_trig = 0, worst_frame = 0;
    for (int n = 0; n < 10000; ++n) {
        const auto q = test::random_in_limits(model, rng);
        Joints reference;
        std::copy(q.begin(), q.end(), reference.begin());
        forward_kinematics(model, q.data(), data);
        const IkBranch branch = ik.branch_of(q.data());
        const IkContinuation next = ik.solve_continuous(data.flange, reference, branch);
        ASSERT_EQ(next.status, IkStatus::kOk) << "sample " << n;
        const IkNearest nearest = ik.solve_nearest(data.flange, reference, branch);
        ASSERT_TRUE(nearest.found);
        for (int j = 0; j < kArmJoints; ++j) {
            ASSERT_EQ(next.joints[j], nearest.joints[j]);
            worst_trig =
                std::max({worst_trig, std::abs(next.trig.cos[j] - std::cos(next.joints[j])),
                          std::abs(next.trig.sin[j] - std::sin(next.joints[j]))});
        }
        forward_kinematics_frames(model, next.joints.data(), from_q);
        forward_kinematics_frames(model, next.trig, from_trig);
        for (int i = 1; i <= kArmJoints; ++i) {
            worst_frame = std::max(
                {worst_frame,
                 (from_q.frames[i].translation - from_trig.frames[i].translation)
                     .cwiseAbs()
                     .maxCoeff(),
                 (from_q.frames[i].rotation - from_trig.frames[i].rotation).cwiseAbs().maxCoeff()});
        }
    }
    // Not 1e-16: near a stretched elbow q3 = acos(cos gamma) is ill-conditioned while its cosine
    // and sine are cos gamma and sqrt(1 - cos^2 gamma) themselves (measured: 2e-14).
    EXPECT_LT(worst_trig, 1e-13);
    EXPECT_LT(worst_frame, 1e-13);
    std::printf("worst cosine/sine %.3g, worst frame entry %.3g (m or 1)\n", worst_trig,
                worst_frame);
}

TEST(InverseKinematics, SolveNearestReportsASolutionOnlyOutsideTheLimits) {
    const RobotModel model = test::load_kr15();
    InverseKinematics ik(model);
    KinematicsData data(model);
    Joints q{0.3, -0.6, 0.4, 0.2, 0.5, 0.1};
    forward_kinematics(model, q.data(), data);
    const IkNearest inside = ik.solve_nearest(data.flange, q);
    ASSERT_TRUE(inside.found);
    EXPECT_FALSE(inside.outside_limits);
    for (int j = 0; j < kArmJoints; ++j)
        EXPECT_NEAR(inside.joints[j], q[j], 1e-9);
    // Unreachable: no solution at all.
    Transform far = data.flange;
    far.translation = Eigen::Vector3d(10, 0, 0);
    const IkNearest none = ik.solve_nearest(far, q);
    EXPECT_FALSE(none.found);
    EXPECT_FALSE(none.outside_limits);
}
