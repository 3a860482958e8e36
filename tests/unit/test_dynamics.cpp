// Dynamics of the KR15 model: RNEA, mass matrix, Coriolis and gravity against orocos KDL
// (ChainIdSolver_RNE, ChainDynParam) with and without a payload; the mass matrix against RNEA
// differences and the kinetic energy; gravity against the potential energy's gradient; the power
// balance dT/dt = qd . (tau - g); a gravity-compensated arm stays put; bad inertials refused.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "test_support.hpp"
#include "trajswarm/robot/dynamics.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"

using namespace trajswarm;
using trajswarm::test::load_kr15;

namespace {

Payload test_payload() {
    Payload p;
    p.mass = 15.0;
    p.centre_of_mass = Eigen::Vector3d(0.02, -0.03, 0.12);
    p.inertia << 0.09, 0.004, -0.002, 0.004, 0.07, 0.003, -0.002, 0.003, 0.05;
    return p;
}

KDL::Chain kdl_chain(const Payload* payload) {
    KDL::Tree tree;
    EXPECT_TRUE(kdl_parser::treeFromFile(test::deploy_path("robots/kr15/kr15.urdf"), tree));
    KDL::Chain chain;
    EXPECT_TRUE(tree.getChain("base_link", "tool0", chain));
    if (payload) {
        const Eigen::Vector3d& c = payload->centre_of_mass;
        const Eigen::Matrix3d& i = payload->inertia;
        chain.addSegment(KDL::Segment(
            "payload", KDL::Joint(KDL::Joint::None), KDL::Frame::Identity(),
            KDL::RigidBodyInertia(
                payload->mass, KDL::Vector(c.x(), c.y(), c.z()),
                KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)))));
    }
    return chain;
}

struct State {
    std::array<double, 6> q{}, qd{}, qdd{};
};

State random_state(const RobotModel& robot, std::mt19937_64& rng) {
    State s;
    s.q = test::random_in_limits(robot, rng);
    std::uniform_real_distribution<double> unit(-1, 1);
    for (int j = 0; j < 6; ++j) {
        s.qd[j] = unit(rng) * robot.limits()[j].velocity;
        s.qdd[j] = unit(rng) * robot.limits()[j].acceleration;
    }
    return s;
}

std::string kr15_urdf_text() {
    std::ifstream in(test::deploy_path("robots/kr15/kr15.urdf"));
    std::stringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
}

std::string refusal(const std::string& xml) {
    try {
        RobotModel::from_urdf_string(xml);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

void compare_with_kdl(const Payload* payload) {
    const RobotModel robot = load_kr15();
    const DynamicsModel model(robot, payload ? *payload : Payload{});
    DynamicsData data(model);
    KDL::Chain chain = kdl_chain(payload);
    ASSERT_EQ(chain.getNrOfJoints(), 6u);
    KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(0, 0, -9.81));
    KDL::ChainDynParam params(chain, KDL::Vector(0, 0, -9.81));
    KDL::JntArray kq(6), kqd(6), kqdd(6), ktau(6), kcor(6), kgrav(6);
    KDL::JntSpaceInertiaMatrix kmass(6);
    KDL::Wrenches no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero());
    std::mt19937_64 rng(payload ? 19 : 91);
    double worst_tau = 0, worst_mass = 0, worst_coriolis = 0, worst_gravity = 0, largest_tau = 0;
    for (int n = 0; n < 2000; ++n) {
        const State s = random_state(robot, rng);
        for (int j = 0; j < 6; ++j) {
            kq(j) = s.q[j];
            kqd(j) = s.qd[j];
            kqdd(j) = s.qdd[j];
        }
        ASSERT_GE(rne.CartToJnt(kq, kqd, kqdd, no_wrenches, ktau), 0);
        ASSERT_GE(params.JntToMass(kq, kmass), 0);
        ASSERT_GE(params.JntToCoriolis(kq, kqd, kcor), 0);
        ASSERT_GE(params.JntToGravity(kq, kgrav), 0);
        inverse_dynamics(model, s.q.data(), s.qd.data(), s.qdd.data(), data);
        const Eigen::VectorXd tau = data.tau;
        compute_mass_matrix(model, s.q.data(), data);
        compute_nonlinear_effects(model, s.q.data(), s.qd.data(), data);
        compute_gravity(model, s.q.data(), data);
        for (int r = 0; r < 6; ++r) {
            largest_tau = std::max(largest_tau, std::abs(tau(r)));
            worst_tau = std::max(worst_tau, std::abs(tau(r) - ktau(r)));
            worst_gravity = std::max(worst_gravity, std::abs(data.gravity_torque(r) - kgrav(r)));
            worst_coriolis = std::max(
                worst_coriolis, std::abs(data.nonlinear(r) - data.gravity_torque(r) - kcor(r)));
            for (int c = 0; c < 6; ++c)
                worst_mass = std::max(worst_mass, std::abs(data.mass_matrix(r, c) - kmass(r, c)));
        }
    }
    EXPECT_GT(largest_tau, 100.0);  // the comparison is not between zeros
    EXPECT_LT(worst_tau, 1e-9);
    EXPECT_LT(worst_mass, 1e-9);
    EXPECT_LT(worst_coriolis, 1e-9);
    EXPECT_LT(worst_gravity, 1e-9);
}

}  // namespace

TEST(Dynamics, ShippedModelHasMassOnEveryMovedLink) {
    const RobotModel robot = load_kr15();
    ASSERT_EQ(robot.link_inertias().size(), 6u);
    for (const LinkInertia& link : robot.link_inertias())
        EXPECT_GT(link.mass, 0.5);
    // Assumed total 235 kg (docs/robot.md), base included.
    EXPECT_NEAR(robot.moving_mass() + robot.base_mass(), 235.0, 0.01);
    EXPECT_TRUE(robot.has_torque_limits());
}

TEST(Dynamics, RneaMassCoriolisGravityEqualKdlOnRandomStates) {
    compare_with_kdl(nullptr);
}

TEST(Dynamics, WithPayloadEqualKdlOnRandomStates) {
    const Payload payload = test_payload();
    compare_with_kdl(&payload);
}

TEST(Dynamics, MassMatrixEqualsRneaColumnsAndKineticEnergy) {
    const RobotModel robot = load_kr15();
    const DynamicsModel model(robot, test_payload());
    DynamicsData data(model);
    std::mt19937_64 rng(5);
    double worst_columns = 0, worst_energy = 0, worst_symmetry = 0;
    for (int n = 0; n < 500; ++n) {
        const State s = random_state(robot, rng);
        compute_mass_matrix(model, s.q.data(), data);
        const Eigen::MatrixXd mass = data.mass_matrix;
        compute_gravity(model, s.q.data(), data);
        const Eigen::VectorXd g = data.gravity_torque;
        const std::array<double, 6> zero{};
        for (int j = 0; j < 6; ++j) {
            std::array<double, 6> unit{};
            unit[j] = 1.0;
            inverse_dynamics(model, s.q.data(), zero.data(), unit.data(), data);
            worst_columns =
                std::max(worst_columns, (data.tau - g - mass.col(j)).cwiseAbs().maxCoeff());
        }
        const Eigen::Map<const Eigen::VectorXd> qd(s.qd.data(), 6);
        const double t = kinetic_energy(model, s.q.data(), s.qd.data(), data);
        worst_energy = std::max(worst_energy, std::abs(t - 0.5 * qd.dot(mass * qd)) / (1 + t));
        worst_symmetry = std::max(worst_symmetry, (mass - mass.transpose()).cwiseAbs().maxCoeff());
        EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(mass).eigenvalues().minCoeff(), 0);
    }
    EXPECT_LT(worst_columns, 1e-10);
    EXPECT_LT(worst_energy, 1e-12);
    EXPECT_LT(worst_symmetry, 1e-12);
}

TEST(Dynamics, GravityIsTheGradientOfThePotentialEnergy) {
    const RobotModel robot = load_kr15();
    const DynamicsModel model(robot, test_payload());
    DynamicsData data(model);
    std::mt19937_64 rng(6);
    const double h = 1e-6;
    double worst = 0;
    for (int n = 0; n < 300; ++n) {
        const State s = random_state(robot, rng);
        compute_gravity(model, s.q.data(), data);
        for (int j = 0; j < 6; ++j) {
            auto plus = s.q, minus = s.q;
            plus[j] += h;
            minus[j] -= h;
            const double dv = (potential_energy(model, plus.data(), data) -
                               potential_energy(model, minus.data(), data)) /
                              (2 * h);
            worst = std::max(worst, std::abs(dv - data.gravity_torque(j)));
        }
    }
    EXPECT_LT(worst, 1e-5);  // central differences of a ~1e3 J function with h = 1e-6
}

TEST(Dynamics, KineticEnergyRateEqualsPowerOfTheNonGravityTorques) {
    // Along the forward dynamics, dT/dt = qd . (tau - g): finite differences of T along (qd, qdd).
    const RobotModel robot = load_kr15();
    const DynamicsModel model(robot, test_payload());
    DynamicsData data(model);
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> torque(-300, 300);
    const double h = 1e-6;
    double worst = 0;
    for (int n = 0; n < 300; ++n) {
        const State s = random_state(robot, rng);
        std::array<double, 6> tau{};
        for (double& t : tau)
            t = torque(rng);
        forward_dynamics(model, s.q.data(), s.qd.data(), tau.data(), data);
        const Eigen::VectorXd qdd = data.qdd;
        compute_gravity(model, s.q.data(), data);
        double power = 0;
        std::array<double, 6> qp{}, qm{}, vp{}, vm{};
        for (int j = 0; j < 6; ++j) {
            power += s.qd[j] * (tau[j] - data.gravity_torque(j));
            qp[j] = s.q[j] + h * s.qd[j];
            qm[j] = s.q[j] - h * s.qd[j];
            vp[j] = s.qd[j] + h * qdd(j);
            vm[j] = s.qd[j] - h * qdd(j);
        }
        const double rate = (kinetic_energy(model, qp.data(), vp.data(), data) -
                             kinetic_energy(model, qm.data(), vm.data(), data)) /
                            (2 * h);
        worst = std::max(worst, std::abs(rate - power) / (1 + std::abs(power)));
    }
    EXPECT_LT(worst, 1e-5);
}

TEST(Dynamics, FreeMotionConservesEnergyUnderRk4) {
    const RobotModel robot = load_kr15();
    const DynamicsModel model(robot, test_payload());
    DynamicsData data(model);
    std::array<double, 6> q{0.3, -1.2, 0.4, 0.5, 0.8, -0.2}, qd{0.5, 0.2, -0.4, 1.0, -0.5, 0.8};
    const std::array<double, 6> zero{};
    auto energy = [&] {
        return kinetic_energy(model, q.data(), qd.data(), data) +
               potential_energy(model, q.data(), data);
    };
    const double e0 = energy();
    const double dt = 1e-4;
    using V = Eigen::Matrix<double, 12, 1>;
    auto f = [&](const V& x) {
        forward_dynamics(model, x.data(), x.data() + 6, zero.data(), data);
        V d;
        d.head<6>() = x.tail<6>();
        d.tail<6>() = data.qdd;
        return d;
    };
    V x;
    for (int j = 0; j < 6; ++j) {
        x(j) = q[j];
        x(6 + j) = qd[j];
    }
    for (int k = 0; k < 5000; ++k) {  // 0.5 s of free fall
        const V k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2),
                k4 = f(x + dt * k3);
        x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    for (int j = 0; j < 6; ++j) {
        q[j] = x(j);
        qd[j] = x(6 + j);
    }
    const double kinetic = kinetic_energy(model, q.data(), qd.data(), data);
    EXPECT_GT(kinetic, 10.0);  // it really moved
    EXPECT_LT(std::abs(energy() - e0), 1e-6 * (1 + std::abs(e0)));
}

TEST(Dynamics, GravityCompensatedArmStaysPut) {
    const RobotModel robot = load_kr15();
    const DynamicsModel model(robot, test_payload());
    DynamicsData data(model);
    std::mt19937_64 rng(12);
    for (int trial = 0; trial < 5; ++trial) {
        const std::array<double, 6> q0 = test::random_in_limits(robot, rng);
        std::array<double, 6> q = q0, qd{};
        const double dt = 1e-3;
        for (int k = 0; k < 2000; ++k) {  // 2 s, semi-implicit steps with tau = g(q)
            compute_gravity(model, q.data(), data);
            const Eigen::VectorXd tau = data.gravity_torque;
            forward_dynamics(model, q.data(), qd.data(), tau.data(), data);
            for (int j = 0; j < 6; ++j) {
                qd[j] += dt * data.qdd(j);
                q[j] += dt * qd[j];
            }
        }
        double drift = 0;
        for (int j = 0; j < 6; ++j)
            drift = std::max(drift, std::abs(q[j] - q0[j]));
        EXPECT_LT(drift, 1e-9);
        // Without compensation the same arm falls (the check is not vacuous).
        forward_dynamics(model, q0.data(), std::array<double, 6>{}.data(),
                         std::array<double, 6>{}.data(), data);
        EXPECT_GT(data.qdd.cwiseAbs().maxCoeff(), 1.0);
    }
}

TEST(Dynamics, ZeroPayloadAndUnitScaleMatchTheRobot) {
    const RobotModel robot = load_kr15();
    const DynamicsModel plain(robot), heavier(robot, Payload{}, 1.1);
    for (int i = 0; i < 6; ++i) {
        EXPECT_DOUBLE_EQ(plain.link(i).mass, robot.link_inertias()[i].mass);
        EXPECT_NEAR(heavier.link(i).mass, 1.1 * robot.link_inertias()[i].mass, 1e-12);
    }
    EXPECT_THROW(DynamicsModel(robot, Payload{}, 0.0), Error);
    EXPECT_THROW(DynamicsModel(robot, Payload{}, std::nan("")), Error);
}

TEST(Dynamics, BadPayloadsRefused) {
    Payload p = test_payload();
    p.mass = -1;
    EXPECT_THROW(validate_payload(p), Error);
    p = test_payload();
    p.mass = std::nan("");
    EXPECT_THROW(validate_payload(p), Error);
    p = test_payload();
    p.inertia(0, 0) = -0.5;
    EXPECT_THROW(validate_payload(p), Error);
    p = test_payload();
    p.inertia(0, 1) = 0.5;  // asymmetric
    EXPECT_THROW(validate_payload(p), Error);
    p = test_payload();
    p.centre_of_mass.x() = INFINITY;
    EXPECT_THROW(validate_payload(p), Error);
    EXPECT_NO_THROW(validate_payload(test_payload()));
}

TEST(Dynamics, BadInertialsRefusedWithClearMessages) {
    const std::string xml = kr15_urdf_text();
    const std::string link2 = R"(<mass value="23.610"/>)";
    ASSERT_NE(xml.find(link2), std::string::npos);
    auto with = [&](const std::string& from, const std::string& to) {
        std::string changed = xml;
        changed.replace(changed.find(from), from.size(), to);
        return changed;
    };
    std::string message = refusal(with(link2, R"(<mass value="-2.0"/>)"));
    EXPECT_NE(message.find("negative mass"), std::string::npos) << message;
    EXPECT_NE(message.find("link_2"), std::string::npos) << message;

    // ixx = 0.3869 -> -0.3869: indefinite.
    message = refusal(with(R"(ixx="0.3869")", R"(ixx="-0.3869")"));
    EXPECT_NE(message.find("not positive definite"), std::string::npos) << message;
    // A large product of inertia breaks definiteness with positive diagonal terms.
    message = refusal(with(R"(ixy="0.0000" ixz="0.0000" iyy="0.8384")",
                           R"(ixy="2.0" ixz="0.0000" iyy="0.8384")"));
    EXPECT_NE(message.find("not positive definite"), std::string::npos) << message;

    message = refusal(with(link2, R"(<mass value="nan"/>)"));
    EXPECT_FALSE(message.empty());
    EXPECT_TRUE(message.find("mass") != std::string::npos ||
                message.find("malformed") != std::string::npos)
        << message;
    EXPECT_EQ(refusal(xml), "");
}

TEST(Dynamics, TorqueLimitsChecked) {
    RobotModel robot = load_kr15();
    EXPECT_THROW(robot.set_torque_limits({1, 2, 3}), Error);
    EXPECT_THROW(robot.set_torque_limits({1, 2, 3, 4, 5, -6}), Error);
    EXPECT_THROW(robot.set_torque_limits({1, 2, 3, 4, 5, std::nan("")}), Error);
    robot.set_torque_limits({1, 2, 3, 4, 5, 6});
    EXPECT_DOUBLE_EQ(robot.limits()[5].torque, 6.0);
    EXPECT_DOUBLE_EQ(DynamicsModel(robot).torque_limits()[2], 3.0);
}

TEST(Dynamics, ShippedTorqueLimitsFollowTheirRule) {
    // kr15_limits.yaml: the largest |tau| over 200,000 random poses within the joint limits, at
    // rest, every joint at +-its acceleration limit, rated 15 kg payload 0.1 m past the flange;
    // times 1.1, rounded up to 10 N m.
    const RobotModel robot = load_kr15();
    Payload payload;
    payload.mass = 15;
    payload.centre_of_mass = Eigen::Vector3d(0, 0, 0.1);
    payload.inertia = Eigen::Vector3d(0.06, 0.06, 0.06).asDiagonal();
    const DynamicsModel model(robot, payload);
    DynamicsData data(model);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> sign(-1, 1);
    const std::array<double, 6> rest{};
    double peak[6] = {};
    for (int n = 0; n < 200000; ++n) {
        const std::array<double, 6> q = test::random_in_limits(robot, rng);
        std::array<double, 6> qdd{};
        for (int j = 0; j < 6; ++j)
            qdd[j] = (sign(rng) > 0 ? 1 : -1) * robot.limits()[j].acceleration;
        inverse_dynamics(model, q.data(), rest.data(), qdd.data(), data);
        for (int j = 0; j < 6; ++j)
            peak[j] = std::max(peak[j], std::abs(data.tau(j)));
    }
    for (int j = 0; j < 6; ++j) {
        const double limit = robot.limits()[j].torque;
        EXPECT_GE(limit, 1.1 * peak[j]) << "joint " << j + 1;
        EXPECT_LE(limit, 1.1 * peak[j] + 10.0) << "joint " << j + 1;
    }
}

TEST(Dynamics, ScenarioCarriesTheTorqueLimits) {
    const Scenario scenario = load_scenario(test::deploy_path("scenarios/free.yaml"));
    ASSERT_TRUE(scenario.robot.has_torque_limits());
    EXPECT_DOUBLE_EQ(scenario.robot.limits()[1].torque, 1630.0);
    EXPECT_DOUBLE_EQ(scenario.robot.limits()[5].torque, 10.0);
}

TEST(Dynamics, ScenarioRefusesBadTorqueLimits) {
    // free.yaml with its limits file replaced by one whose torque_limits hold a negative value.
    const std::string folder = ::testing::TempDir() + "trajswarm_torque_limits/";
    std::filesystem::create_directories(folder);
    std::ifstream in(test::deploy_path("scenarios/free.yaml"));
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    const std::string urdf = "../robots/kr15/kr15.urdf", limits = "../robots/kr15/kr15_limits.yaml";
    yaml.replace(yaml.find(urdf), urdf.size(), test::deploy_path("robots/kr15/kr15.urdf"));
    yaml.replace(yaml.find(limits), limits.size(), folder + "limits.yaml");
    std::ofstream(folder + "free.yaml") << yaml;
    std::ofstream(folder + "limits.yaml") << "acceleration_limits: [5.5, 5.5, 5.5, 14, 14, 27]\n"
                                          << "torque_limits: [970, 1630, -570, 110, 120, 10]\n";
    try {
        load_scenario(folder + "free.yaml");
        FAIL() << "a negative torque limit was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("torque_limits"), std::string::npos) << e.what();
    }
    std::ofstream(folder + "limits.yaml")
        << "acceleration_limits: [5.5, 5.5, 5.5, 14, 14, 27]\ntorque_limits: [1, 2, 3]\n";
    EXPECT_THROW(load_scenario(folder + "free.yaml"), Error);
    std::ofstream(folder + "limits.yaml")
        << "acceleration_limits: [5.5, 5.5, 5.5, 14, 14, 27]\ntorque_limits: [1, 2, 3, 4, 5, 6]\n";
    EXPECT_DOUBLE_EQ(load_scenario(folder + "free.yaml").robot.limits()[3].torque, 4.0);
}
