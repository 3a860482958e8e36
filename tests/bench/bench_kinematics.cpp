// FK, FK + Jacobian and IK (all solutions) against orocos KDL's FK and Jacobian solvers, same run.
// Reproduce (see docs/benchmarks.md):
//   build/tests/bench/bench_kinematics --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "trajswarm/robot/inverse_kinematics.hpp"
#include "trajswarm/robot/kinematics.hpp"

using namespace trajswarm;

namespace {

const std::string kUrdf = std::string(TRAJSWARM_DEPLOY_DIR) + "/robots/kr15/kr15.urdf";

// A fixed set of in-limit configurations cycled through, so branch prediction cannot learn one.
std::vector<Joints> configurations(const RobotModel& model) {
    std::mt19937_64 rng(99);
    std::vector<Joints> qs(1024);
    for (auto& q : qs) {
        for (int j = 0; j < kArmJoints; ++j) {
            std::uniform_real_distribution<double> u(model.limits()[j].lower,
                                                     model.limits()[j].upper);
            q[j] = u(rng);
        }
    }
    return qs;
}

// The robot, its IK, a workspace, the configurations with their flange poses and branches.
struct Arm {
    Arm()
        : model(RobotModel::from_urdf_file(kUrdf)),
          ik(model),
          data(model),
          qs(configurations(model)) {
        for (const auto& q : qs) {
            forward_kinematics(model, q.data(), data);
            poses.push_back(data.flange);
            branches.push_back(ik.branch_of(q.data()));
        }
    }
    // The index of the next configuration, cycling.
    std::size_t next_index() { return i++ & 1023; }
    const Joints& next() { return qs[next_index()]; }
    RobotModel model;
    InverseKinematics ik;
    KinematicsData data;
    std::vector<Joints> qs;
    std::vector<Transform> poses;
    std::vector<IkBranch> branches;
    std::size_t i = 0;
};

// KDL's chain and solvers for the same robot.
struct KdlArm {
    KdlArm() : chain(make_chain()), fk(chain), jacobian_solver(chain), q(6), jacobian(6) {}
    static KDL::Chain make_chain() {
        KDL::Tree tree;
        kdl_parser::treeFromFile(kUrdf, tree);
        KDL::Chain chain;
        tree.getChain("base_link", "tool0", chain);
        return chain;
    }
    // FK at c into frame (q holds c afterwards).
    void forward(const Joints& c) {
        for (int j = 0; j < kArmJoints; ++j)
            q(j) = c[j];
        fk.JntToCart(q, frame);
    }
    KDL::Chain chain;
    KDL::ChainFkSolverPos_recursive fk;
    KDL::ChainJntToJacSolver jacobian_solver;
    KDL::JntArray q;
    KDL::Frame frame;
    KDL::Jacobian jacobian;
};

// Per iteration: FK at the next configuration of the cycle, then `after` (the rest of what the
// benchmark times, on the arm's workspace).
template <typename After>
void time_trajswarm_fk(benchmark::State& state, After after) {
    Arm arm;
    for (auto _ : state) {
        forward_kinematics(arm.model, arm.next().data(), arm.data);
        after(arm);
    }
}

// The same with KDL's FK solver.
template <typename After>
void time_kdl_fk(benchmark::State& state, After after) {
    Arm arm;
    KdlArm kdl;
    for (auto _ : state) {
        kdl.forward(arm.next());
        after(kdl);
    }
}

void BM_Trajswarm_FK(benchmark::State& state) {
    time_trajswarm_fk(
        state, [](Arm& arm) { benchmark::DoNotOptimize(arm.data.flange.translation.data()); });
}
BENCHMARK(BM_Trajswarm_FK);

void BM_KDL_FK(benchmark::State& state) {
    time_kdl_fk(state, [](KdlArm& kdl) { benchmark::DoNotOptimize(kdl.frame.p.data); });
}
BENCHMARK(BM_KDL_FK);

void BM_Trajswarm_FK_Jacobian(benchmark::State& state) {
    time_trajswarm_fk(state, [](Arm& arm) {
        compute_jacobian(arm.model, arm.data);
        benchmark::DoNotOptimize(arm.data.jacobian.data());
    });
}
BENCHMARK(BM_Trajswarm_FK_Jacobian);

void BM_KDL_FK_Jacobian(benchmark::State& state) {
    time_kdl_fk(state, [](KdlArm& kdl) {
        kdl.jacobian_solver.JntToJac(kdl.q, kdl.jacobian);
        benchmark::DoNotOptimize(kdl.jacobian.data.data());
    });
}
BENCHMARK(BM_KDL_FK_Jacobian);

void BM_Trajswarm_IK_AllSolutions(benchmark::State& state) {
    Arm arm;
    IkSolutionSet set;
    for (auto _ : state)
        benchmark::DoNotOptimize(arm.ik.solve(arm.poses[arm.next_index()], set));
}
BENCHMARK(BM_Trajswarm_IK_AllSolutions);

void BM_Trajswarm_IK_NearestOnBranch(benchmark::State& state) {
    Arm arm;
    for (auto _ : state) {
        const std::size_t k = arm.next_index();
        const IkNearest out = arm.ik.solve_nearest(arm.poses[k], arm.qs[k], arm.branches[k]);
        benchmark::DoNotOptimize(out.joints.data());
    }
}
BENCHMARK(BM_Trajswarm_IK_NearestOnBranch);

}  // namespace

BENCHMARK_MAIN();
