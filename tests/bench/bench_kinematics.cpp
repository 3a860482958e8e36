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
std::vector<std::array<double, 6>> configurations(const RobotModel& model) {
    std::mt19937_64 rng(99);
    std::vector<std::array<double, 6>> qs(1024);
    for (auto& q : qs) {
        for (int j = 0; j < 6; ++j) {
            std::uniform_real_distribution<double> u(model.limits()[j].lower,
                                                     model.limits()[j].upper);
            q[j] = u(rng);
        }
    }
    return qs;
}

KDL::Chain kdl_chain() {
    KDL::Tree tree;
    kdl_parser::treeFromFile(kUrdf, tree);
    KDL::Chain chain;
    tree.getChain("base_link", "tool0", chain);
    return chain;
}

void BM_Trajswarm_FK(benchmark::State& state) {
    const RobotModel model = RobotModel::from_urdf_file(kUrdf);
    KinematicsData data(model);
    const auto qs = configurations(model);
    std::size_t i = 0;
    for (auto _ : state) {
        forward_kinematics(model, qs[i++ & 1023].data(), data);
        benchmark::DoNotOptimize(data.flange.translation.data());
    }
}
BENCHMARK(BM_Trajswarm_FK);

void BM_KDL_FK(benchmark::State& state) {
    const RobotModel model = RobotModel::from_urdf_file(kUrdf);
    const auto qs = configurations(model);
    KDL::Chain chain = kdl_chain();
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::JntArray q(6);
    KDL::Frame frame;
    std::size_t i = 0;
    for (auto _ : state) {
        const auto& c = qs[i++ & 1023];
        for (int j = 0; j < 6; ++j)
            q(j) = c[j];
        fk.JntToCart(q, frame);
        benchmark::DoNotOptimize(frame.p.data);
    }
}
BENCHMARK(BM_KDL_FK);

void BM_Trajswarm_FK_Jacobian(benchmark::State& state) {
    const RobotModel model = RobotModel::from_urdf_file(kUrdf);
    KinematicsData data(model);
    const auto qs = configurations(model);
    std::size_t i = 0;
    for (auto _ : state) {
        forward_kinematics(model, qs[i++ & 1023].data(), data);
        compute_jacobian(model, data);
        benchmark::DoNotOptimize(data.jacobian.data());
    }
}
BENCHMARK(BM_Trajswarm_FK_Jacobian);

void BM_KDL_FK_Jacobian(benchmark::State& state) {
    const RobotModel model = RobotModel::from_urdf_file(kUrdf);
    const auto qs = configurations(model);
    KDL::Chain chain = kdl_chain();
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac(chain);
    KDL::JntArray q(6);
    KDL::Frame frame;
    KDL::Jacobian j(6);
    std::size_t i = 0;
    for (auto _ : state) {
        const auto& c = qs[i++ & 1023];
        for (int k = 0; k < 6; ++k)
            q(k) = c[k];
        fk.JntToCart(q, frame);
        jac.JntToJac(q, j);
        benchmark::DoNotOptimize(j.data.data());
    }
}
BENCHMARK(BM_KDL_FK_Jacobian);

void BM_Trajswarm_IK_AllSolutions(benchmark::State& state) {
    const RobotModel model = RobotModel::from_urdf_file(kUrdf);
    KinematicsData data(model);
    const InverseKinematics ik(model);
    std::vector<Transform> poses;
    for (const auto& q : configurations(model)) {
        forward_kinematics(model, q.data(), data);
        poses.push_back(data.flange);
    }
    IkSolutionSet set;
    std::size_t i = 0;
    for (auto _ : state) {
        ik.solve(poses[i++ & 1023], set);
        benchmark::DoNotOptimize(set.count);
    }
}
BENCHMARK(BM_Trajswarm_IK_AllSolutions);

void BM_Trajswarm_IK_NearestOnBranch(benchmark::State& state) {
    const RobotModel model = RobotModel::from_urdf_file(kUrdf);
    KinematicsData data(model);
    const InverseKinematics ik(model);
    const auto qs = configurations(model);
    std::vector<Transform> poses;
    std::vector<IkBranch> branches;
    for (const auto& q : qs) {
        forward_kinematics(model, q.data(), data);
        poses.push_back(data.flange);
        branches.push_back(ik.branch_of(q.data()));
    }
    double out[6];
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t k = i++ & 1023;
        ik.solve_nearest(poses[k], qs[k].data(), out, &branches[k]);
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_Trajswarm_IK_NearestOnBranch);

}  // namespace

BENCHMARK_MAIN();
