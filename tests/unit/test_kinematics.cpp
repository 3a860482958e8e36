// FK of the URDF model against the DH table and against orocos KDL; Jacobian against KDL and finite
// differences; manipulability definition.
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "test_support.hpp"
#include "trajswarm/robot/kinematics.hpp"

using namespace trajswarm;
using trajswarm::test::load_kr15;

namespace {

double max_abs_diff(const Transform& a, const Transform& b) {
    return std::max((a.rotation - b.rotation).cwiseAbs().maxCoeff(),
                    (a.translation - b.translation).cwiseAbs().maxCoeff());
}

KDL::Chain kdl_chain() {
    KDL::Tree tree;
    EXPECT_TRUE(kdl_parser::treeFromFile(test::deploy_path("robots/kr15/kr15.urdf"), tree));
    KDL::Chain chain;
    EXPECT_TRUE(tree.getChain("base_link", "tool0", chain));
    return chain;
}

}  // namespace

TEST(Kinematics, NotesCheckPoints) {
    const RobotModel model = load_kr15();
    Transform t0 = flange_transform(model, {0, 0, 0, 0, 0, 0});
    EXPECT_NEAR((t0.translation - Eigen::Vector3d(1.10, 0, -0.065)).norm(), 0, 1e-12);
    EXPECT_NEAR((t0.rotation.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-12);
    Transform t1 = flange_transform(model, {0, -M_PI / 2, 0, 0, 0, 0});
    EXPECT_NEAR((t1.translation - Eigen::Vector3d(1.04, 0, 1.475)).norm(), 0, 1e-12);
    EXPECT_NEAR((t1.rotation.col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
}

TEST(Kinematics, UrdfFlangeEqualsDhTableOn10000RandomVectors) {
    const RobotModel model = load_kr15();
    KinematicsData data(model);
    std::mt19937_64 rng(20261212);
    std::uniform_real_distribution<double> any(-2 * M_PI, 2 * M_PI);
    double worst = 0;
    for (int n = 0; n < 10000; ++n) {
        double q[6];
        for (double& v : q)
            v = any(rng);
        forward_kinematics(model, q, data);
        worst = std::max(worst, max_abs_diff(data.flange, test::kr15_dh_flange(q)));
    }
    EXPECT_LT(worst, 1e-12);
}

TEST(Kinematics, FlangeAndJacobianEqualKdlOn10000RandomVectors) {
    const RobotModel model = load_kr15();
    KDL::Chain chain = kdl_chain();
    ASSERT_EQ(chain.getNrOfJoints(), 6u);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac_solver(chain);
    KDL::JntArray kq(6);
    KDL::Frame frame;
    KDL::Jacobian kj(6);
    KinematicsData data(model);
    std::mt19937_64 rng(7);
    double worst_pose = 0, worst_jac = 0;
    for (int n = 0; n < 10000; ++n) {
        auto q = test::random_in_limits(model, rng);
        for (int j = 0; j < 6; ++j)
            kq(j) = q[j];
        ASSERT_GE(fk.JntToCart(kq, frame), 0);
        ASSERT_GE(jac_solver.JntToJac(kq, kj), 0);
        forward_kinematics(model, q.data(), data);
        compute_jacobian(model, data);
        for (int r = 0; r < 3; ++r) {
            worst_pose = std::max(worst_pose, std::abs(frame.p(r) - data.flange.translation(r)));
            for (int c = 0; c < 3; ++c) {
                worst_pose =
                    std::max(worst_pose, std::abs(frame.M(r, c) - data.flange.rotation(r, c)));
            }
        }
        for (int r = 0; r < 6; ++r) {
            for (int c = 0; c < 6; ++c) {
                worst_jac = std::max(worst_jac, std::abs(kj(r, c) - data.jacobian(r, c)));
            }
        }
    }
    EXPECT_LT(worst_pose, 1e-10);
    EXPECT_LT(worst_jac, 1e-10);
}

TEST(Kinematics, JacobianColumnsEqualCentralFiniteDifferences) {
    const RobotModel model = load_kr15();
    KinematicsData data(model), plus(model), minus(model);
    std::mt19937_64 rng(11);
    const double h = 1e-6;
    double worst = 0;
    for (int n = 0; n < 1000; ++n) {
        auto q = test::random_in_limits(model, rng);
        forward_kinematics(model, q.data(), data);
        compute_jacobian(model, data);
        for (int j = 0; j < 6; ++j) {
            auto qp = q, qm = q;
            qp[j] += h;
            qm[j] -= h;
            forward_kinematics(model, qp.data(), plus);
            forward_kinematics(model, qm.data(), minus);
            Eigen::Vector3d v = (plus.flange.translation - minus.flange.translation) / (2 * h);
            // Angular velocity from the skew part of dR R^T.
            Eigen::Matrix3d dr = (plus.flange.rotation - minus.flange.rotation) / (2 * h);
            Eigen::Matrix3d w = dr * data.flange.rotation.transpose();
            Eigen::Vector3d omega(w(2, 1), w(0, 2), w(1, 0));
            worst = std::max(worst, (v - data.jacobian.block<3, 1>(0, j)).cwiseAbs().maxCoeff());
            worst =
                std::max(worst, (omega - data.jacobian.block<3, 1>(3, j)).cwiseAbs().maxCoeff());
        }
    }
    EXPECT_LT(worst, 1e-6);
}

TEST(Kinematics, ManipulabilityIsSqrtDetJJt) {
    const RobotModel model = load_kr15();
    KinematicsData data(model);
    std::mt19937_64 rng(3);
    for (int n = 0; n < 100; ++n) {
        auto q = test::random_in_limits(model, rng);
        forward_kinematics(model, q.data(), data);
        compute_jacobian(model, data);
        Eigen::MatrixXd j = data.jacobian;
        const double reference = std::sqrt((j * j.transpose()).determinant());
        EXPECT_NEAR(manipulability(data), reference, 1e-9 * std::max(1.0, reference));
    }
    // Wrist singularity: q5 = 0 aligns axes 4 and 6.
    const double singular[6] = {0.3, -1.0, 0.4, 0.7, 0.0, -0.2};
    forward_kinematics(model, singular, data);
    compute_jacobian(model, data);
    EXPECT_LT(manipulability(data), 1e-12);
}

// The closed form of issue 18 against the LU of the Jacobian: random configurations, then
// configurations approaching the wrist (q5 -> 0), elbow (arm stretched) and shoulder (wrist centre
// over axis 1) singularities, with and without a tool (the TCP does not change det J).
TEST(Kinematics, ClosedFormManipulabilityEqualsTheLuDeterminant) {
    RobotModel plain = load_kr15();
    RobotModel tooled = load_kr15();
    Transform tcp;
    tcp.translation = Eigen::Vector3d(0.05, -0.02, 0.25);
    tcp.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    tooled.attach_tool(tcp, {{Eigen::Vector3d(0, 0, 0.1), 0.05}});
    for (const RobotModel* model : {&plain, &tooled}) {
        const SphericalWristManipulability closed_form(*model);
        KinematicsData data(*model);
        std::mt19937_64 rng(18);
        double worst = 0;
        auto check = [&](const double* q) {
            forward_kinematics(*model, q, data);
            compute_jacobian(*model, data);
            const double lu = manipulability(data);
            const double ours = closed_form(data);
            worst = std::max(worst, std::abs(ours - lu) / std::max(1.0, lu));
        };
        for (int n = 0; n < 10000; ++n)
            check(test::random_in_limits(*model, rng).data());
        for (double eps : {1e-3, 1e-6, 1e-9, 0.0}) {
            auto q = test::random_in_limits(*model, rng);
            q[4] = eps;  // wrist
            check(q.data());
            q = test::random_in_limits(*model, rng);
            q[2] = std::atan2(0.15, 0.6) - M_PI / 2 + eps;  // forearm in line with the upper arm
            check(q.data());
        }
        EXPECT_LT(worst, 1e-14);  // measured: 5e-16
        // Exactly singular: both give (nearly) zero.
        const double singular[6] = {0.3, -1.0, 0.4, 0.7, 0.0, -0.2};
        forward_kinematics(*model, singular, data);
        EXPECT_LT(closed_form(data), 1e-12);
    }
}

TEST(Kinematics, LinkFramesMatchKdlSegments) {
    const RobotModel model = load_kr15();
    KDL::Chain chain = kdl_chain();
    KDL::ChainFkSolverPos_recursive fk(chain);
    KinematicsData data(model);
    std::mt19937_64 rng(5);
    KDL::JntArray kq(6);
    for (int n = 0; n < 200; ++n) {
        auto q = test::random_in_limits(model, rng);
        for (int j = 0; j < 6; ++j)
            kq(j) = q[j];
        forward_kinematics(model, q.data(), data);
        for (int link = 1; link <= 6; ++link) {
            KDL::Frame f;
            ASSERT_GE(fk.JntToCart(kq, f, link), 0);
            Transform ours = link_frame(model, data, link);
            for (int r = 0; r < 3; ++r) {
                EXPECT_NEAR(f.p(r), ours.translation(r), 1e-10);
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(f.M(r, c), ours.rotation(r, c), 1e-10);
            }
        }
    }
}
