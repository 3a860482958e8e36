// Torque as a feasibility condition (a scenario's `enforce_torque_limits: true`): the key is
// validated; the export slows the rows until every torque, recomputed from the rows by orocos
// KDL's ChainIdSolver_RNE, is within its limit; gravity alone beyond a limit is reported
// infeasible with the joint and the time; the cost includes the slowing; scenarios without the
// key cost exactly what they cost before the torque term existed.
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

using namespace trajswarm;

namespace {

// free.yaml with a gripper carrying the rated 15 kg, 0.1 m past the flange (payload in the
// flange frame).
constexpr double kPayloadMass = 15.0;
const Eigen::Vector3d kPayloadCentre(0.0, 0.0, 0.1);
const char* const kToolBlock =
    "tool:\n"
    "  name: gripper\n"
    "  tcp: {position: [0, 0, 0.1]}\n"
    "  spheres: [{position: [0, 0, 0.05], radius: 0.04}]\n"
    "  payload: {mass: 15, centre_of_mass: [0, 0, 0.1], inertia: [0.05, 0.05, 0.02, 0, 0, 0]}\n";

ScenarioSources gripper_sources(bool enforce, const std::vector<double>& torque_limits) {
    ScenarioSources s = read_scenario_sources(test::deploy_path("scenarios/free.yaml"));
    const std::size_t start = s.yaml.find("\nstart:");
    EXPECT_NE(start, std::string::npos);
    s.yaml.insert(start + 1, kToolBlock);
    if (enforce)
        s.yaml += "enforce_torque_limits: true\n";
    s.torque_limits = torque_limits;
    return s;
}

std::vector<double> x_of(const CostModel& model) {
    const Eigen::VectorXd guess = model.path().initial_guess();
    return std::vector<double>(guess.data(), guess.data() + guess.size());
}

// Joint torques of every row by KDL's RNE on the URDF chain plus the payload segment; with
// at_rest, the torques that hold each row's configuration (qd = qdd = 0).
std::vector<std::array<double, 6>> kdl_torques(const std::vector<TrajectoryRow>& rows,
                                               bool at_rest = false) {
    KDL::Tree tree;
    EXPECT_TRUE(kdl_parser::treeFromFile(test::deploy_path("robots/kr15/kr15.urdf"), tree));
    KDL::Chain chain;
    EXPECT_TRUE(tree.getChain("base_link", "tool0", chain));
    chain.addSegment(KDL::Segment(
        "payload", KDL::Joint(KDL::Joint::None), KDL::Frame::Identity(),
        KDL::RigidBodyInertia(
            kPayloadMass, KDL::Vector(kPayloadCentre.x(), kPayloadCentre.y(), kPayloadCentre.z()),
            KDL::RotationalInertia(0.05, 0.05, 0.02, 0, 0, 0))));
    KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(0, 0, -9.81));
    KDL::JntArray q(6), qd(6), qdd(6), tau(6);
    const KDL::Wrenches no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero());
    std::vector<std::array<double, 6>> out;
    for (const TrajectoryRow& row : rows) {
        for (int j = 0; j < 6; ++j) {
            q(j) = row.q[j];
            qd(j) = at_rest ? 0.0 : row.qd[j];
            qdd(j) = at_rest ? 0.0 : row.qdd[j];
        }
        EXPECT_GE(rne.CartToJnt(q, qd, qdd, no_wrenches, tau), 0);
        std::array<double, 6> t{};
        for (int j = 0; j < 6; ++j)
            t[j] = tau(j);
        out.push_back(t);
    }
    return out;
}

// Per joint, the largest |tau_j| over the rows.
std::array<double, 6> peak(const std::vector<std::array<double, 6>>& torques) {
    std::array<double, 6> out{};
    for (const auto& t : torques)
        for (int j = 0; j < 6; ++j)
            out[j] = std::max(out[j], std::abs(t[j]));
    return out;
}

// The largest |tau_j| / limit_j over rows and joints.
double max_ratio(const std::vector<std::array<double, 6>>& torques,
                 const std::vector<double>& limits) {
    const std::array<double, 6> p = peak(torques);
    double ratio = 0.0;
    for (int j = 0; j < 6; ++j)
        ratio = std::max(ratio, p[j] / limits[static_cast<std::size_t>(j)]);
    return ratio;
}

// The shipped limits file's torque limits (N m).
std::vector<double> shipped_torque_limits() {
    return read_scenario_sources(test::deploy_path("scenarios/free.yaml")).torque_limits;
}

// Limits between each joint's largest holding torque and its largest dynamic torque on the
// unscaled rows of the initial guess: statically feasible, dynamically violated.
struct TightCase {
    std::vector<double> limits;
    std::vector<TrajectoryRow> unscaled_rows;
    double unscaled_duration = 0.0;
};

const TightCase& tight_case() {
    static const TightCase* instance = [] {
        auto* c = new TightCase;
        const CostModel model(build_scenario(gripper_sources(false, shipped_torque_limits())));
        const ExportedTrajectory t = export_trajectory(model, x_of(model));
        const std::array<double, 6> gravity = peak(kdl_torques(t.rows, true));
        const std::array<double, 6> moving = peak(kdl_torques(t.rows));
        for (int j = 0; j < 6; ++j)
            c->limits.push_back(std::max(gravity[j] + 0.4 * (moving[j] - gravity[j]), 1.0));
        c->unscaled_rows = t.rows;
        c->unscaled_duration = t.duration;
        return c;
    }();
    return *instance;
}

std::string build_error(const ScenarioSources& sources) {
    try {
        build_scenario(sources);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(TorqueLimits, ScenarioKeyIsValidated) {
    ScenarioSources s = gripper_sources(false, shipped_torque_limits());
    const int line = static_cast<int>(std::count(s.yaml.begin(), s.yaml.end(), '\n')) + 1;
    s.yaml += "enforce_torque_limits: maybe\n";
    const std::string bad = build_error(s);
    EXPECT_NE(bad.find("enforce_torque_limits: expected true or false, got 'maybe'"),
              std::string::npos)
        << bad;
    EXPECT_NE(bad.find("(line " + std::to_string(line) + ")"), std::string::npos) << bad;

    // Without torque limits (the URDF's efforts are 0) the key cannot be honoured.
    ScenarioSources none = gripper_sources(true, {});
    const std::string missing = build_error(none);
    EXPECT_NE(missing.find("enforce_torque_limits: the robot has no torque limit on every joint"),
              std::string::npos)
        << missing;

    EXPECT_FALSE(
        build_scenario(gripper_sources(false, shipped_torque_limits())).enforce_torque_limits);
    EXPECT_TRUE(
        build_scenario(gripper_sources(true, shipped_torque_limits())).enforce_torque_limits);
}

TEST(TorqueLimits, ExportSlowsTheRowsUntilKdlTorquesAreWithinTheLimits) {
    const TightCase& c = tight_case();
    // The unscaled rows exceed the tight limits: the test needs the scaling.
    const double unscaled_ratio = max_ratio(kdl_torques(c.unscaled_rows), c.limits);
    ASSERT_GT(unscaled_ratio, 1.05);

    // Without the key the tight limits change nothing: same rows, torque not judged.
    {
        const CostModel model(build_scenario(gripper_sources(false, c.limits)));
        const ExportedTrajectory t = export_trajectory(model, x_of(model));
        ASSERT_EQ(t.rows.size(), c.unscaled_rows.size());
        for (std::size_t i = 0; i < t.rows.size(); ++i)
            ASSERT_EQ(t.rows[i].q, c.unscaled_rows[i].q);
        EXPECT_FALSE(t.verdict.torque_checked);
        EXPECT_TRUE(t.verdict.feasible) << t.verdict.reasons.front();
    }

    const CostModel model(build_scenario(gripper_sources(true, c.limits)));
    const ExportedTrajectory t = export_trajectory(model, x_of(model));
    const double ratio = max_ratio(kdl_torques(t.rows), c.limits);
    EXPECT_LE(ratio, 1.0 + 1e-9);
    EXPECT_GT(ratio, 0.95);  // slowed just enough, not more
    EXPECT_GT(t.time_scale, t.kinematic_time_scale * 1.02);
    EXPECT_GT(t.duration, c.unscaled_duration * 1.02);
    EXPECT_TRUE(t.verdict.torque_checked);
    EXPECT_LE(t.verdict.max_torque_ratio, 1.0 + 1e-9);
    EXPECT_EQ(t.verdict.rows_over_torque_limits, 0);
    EXPECT_TRUE(t.verdict.feasible) << t.verdict.reasons.front();
    // The cost saw the slowing: its time includes its own torque time scale, and agrees with the
    // exported duration as the unscaled times agree.
    EXPECT_GT(t.cost.torque_time_scale, 1.02);
    EXPECT_NEAR(t.time_ratio(), 1.0, 0.05);

    // The verdict judges the rows: the unscaled rows fail it, naming a joint and a time.
    const TrajectoryVerdict v = check_trajectory(model, c.unscaled_rows, 250.0, true);
    EXPECT_FALSE(v.feasible);
    EXPECT_GT(v.max_torque_ratio, 1.05);
    ASSERT_FALSE(v.reasons.empty());
    EXPECT_NE(v.reasons.back().find("over the torque limits; first: row"), std::string::npos)
        << v.reasons.back();
    EXPECT_NE(v.reasons.back().find("joint_"), std::string::npos) << v.reasons.back();
}

TEST(TorqueLimits, GravityAloneBeyondALimitIsInfeasibleWhateverTheScaling) {
    const TightCase& c = tight_case();
    // Joint 2 cannot even hold the arm at its heaviest row.
    std::vector<double> limits = shipped_torque_limits();
    limits[1] = 0.6 * peak(kdl_torques(c.unscaled_rows, true))[1];
    const CostModel model(build_scenario(gripper_sources(true, limits)));

    const CostBreakdown b = [&] {
        CostWorkspace ws(model);
        return evaluate(model, x_of(model).data(), ws);
    }();
    EXPECT_GT(b.torque_static_samples, 0);
    EXPECT_FALSE(b.feasible);

    const ExportedTrajectory t = export_trajectory(model, x_of(model));
    EXPECT_FALSE(t.verdict.feasible);
    EXPECT_GT(t.verdict.static_torque_rows, 0);
    const auto reason =
        std::find_if(t.verdict.reasons.begin(), t.verdict.reasons.end(), [](const std::string& r) {
            return r.find("gravity alone exceeds a torque limit") != std::string::npos;
        });
    ASSERT_NE(reason, t.verdict.reasons.end());
    EXPECT_NE(reason->find("joint joint_2 holds"), std::string::npos) << *reason;
    EXPECT_NE(reason->find("(t = "), std::string::npos) << *reason;
    EXPECT_GT(max_ratio(kdl_torques(t.rows), limits), 1.0);
}

TEST(TorqueLimits, CostIncludesTheScalingWithoutAllocating) {
    const TightCase& c = tight_case();
    const CostModel off(build_scenario(gripper_sources(false, c.limits)));
    const CostModel on(build_scenario(gripper_sources(true, c.limits)));
    CostWorkspace ws_off(off), ws_on(on);
    const std::vector<double> x = x_of(off);
    const CostBreakdown a = evaluate(off, x.data(), ws_off);
    const CostBreakdown b = evaluate(on, x.data(), ws_on);
    EXPECT_EQ(a.torque_time_scale, 1.0);
    EXPECT_EQ(a.torque_static_samples, 0);
    EXPECT_GT(b.torque_time_scale, 1.02);
    EXPECT_EQ(b.execution_time, a.execution_time * b.torque_time_scale);
    EXPECT_GT(b.total, a.total);
    const long before = test::allocation_count();
    int different = 0;
    for (int i = 0; i < 20; ++i)
        different += evaluate(on, x.data(), ws_on).total != b.total;
    EXPECT_EQ(test::allocation_count() - before, 0);
    EXPECT_EQ(different, 0);
    // Generous limits: the torque term is exactly neutral.
    std::vector<double> generous = c.limits;
    for (double& l : generous)
        l *= 1000.0;
    const CostModel loose(build_scenario(gripper_sources(true, generous)));
    CostWorkspace ws_loose(loose);
    EXPECT_EQ(evaluate(loose, x.data(), ws_loose).total, a.total);
}

// Costs of the shipped scenarios (initial guess and 5 seeded random vectors) as computed at
// 9a6e4f8, before the torque term existed: a scenario without `enforce_torque_limits` costs the
// same to the last bit. (A deliberate change of the cost's arithmetic re-records them: the
// obstacle scenarios were re-recorded when forward kinematics started taking the IK's cosines and
// sines, issue 18, which moves the obstacle term by 1-3 units in the last place of the total.)
TEST(TorqueLimits, ScenariosWithoutTheKeyCostWhatTheyCostBefore) {
    struct Golden {
        const char* scenario;
        double total[6];
    };
    const Golden golden[] = {
        {"free",
         {0x1.04114b9949e9ap+1, 0x1.3169e0014f2eep+9, 0x1.957484d767f48p+9, 0x1.b08c1a0bd812p+2,
          0x1.54808fe7af417p+3, 0x1.6b86b333a5fdep+3}},
        {"one_obstacle",
         {0x1.27e70c5cc68b3p+12, 0x1.591851b53685dp+11, 0x1.01fc27cc20006p+11, 0x1.411d3608d83p+8,
          0x1.24f4d0134b921p+11, 0x1.6fc80ed633327p+11}},
        {"two_obstacles",
         {0x1.4bae1b996a9f4p+13, 0x1.8ccc6a3af94c7p+11, 0x1.8e667a2e30e92p+11,
          0x1.d820f6443a8a8p+10, 0x1.3e510aa204a65p+13, 0x1.453a7b59ad8fbp+12}},
    };
    for (const Golden& g : golden) {
        for (const bool explicit_off : {false, true}) {
            ScenarioSources s = read_scenario_sources(
                test::deploy_path(std::string("scenarios/") + g.scenario + ".yaml"));
            if (explicit_off)
                s.yaml += "enforce_torque_limits: false\n";
            const CostModel model(build_scenario(s));
            CostWorkspace ws(model);
            std::mt19937_64 rng(2026);
            for (int i = 0; i < 6; ++i) {
                Eigen::VectorXd x = model.path().initial_guess();
                if (i > 0) {
                    for (Eigen::Index k = 0; k < x.size(); ++k) {
                        std::uniform_real_distribution<double> u(model.path().lower_bounds()[k],
                                                                 model.path().upper_bounds()[k]);
                        x[k] = u(rng);
                    }
                }
                EXPECT_EQ(evaluate(model, x.data(), ws).total, g.total[i])
                    << g.scenario << " vector " << i << (explicit_off ? " (key false)" : "");
            }
        }
    }
}
