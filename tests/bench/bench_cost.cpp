// Cost evaluations per second on one core for each shipped scenario at 64 and 128 samples, and
// where the time goes: path (NURBS + orientation), IK, FK + Jacobian + manipulability, collision,
// timing. Each phase is timed on its own over the same samples as a full evaluation of the default
// initial guess; "rest" in docs/benchmarks.md is the full time minus the phases.
// Reproduce: see docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <memory>

#include "trajswarm/problem/trajectory_cost.hpp"

using namespace trajswarm;

namespace {

const char* kScenarios[] = {"free", "one_obstacle", "two_obstacles"};

struct Fixture {
    Fixture(int scenario_index, int samples) {
        Scenario sc = load_scenario(std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/" +
                                    kScenarios[scenario_index] + ".yaml");
        sc.samples = samples;
        model = std::make_unique<CostModel>(sc);
        ws = std::make_unique<CostWorkspace>(*model);
        x = model->path().initial_guess();
        evaluate(*model, x.data(), *ws);  // fills the workspace with the path's samples
        targets.resize(static_cast<std::size_t>(samples));
        for (int k = 0; k < samples; ++k) {
            const auto& o = ws->orientations.col(k);
            targets[k].rotation = Eigen::Quaterniond(o[0], o[1], o[2], o[3]).toRotationMatrix();
            targets[k].translation = ws->positions.col(k);
        }
    }
    std::unique_ptr<CostModel> model;
    std::unique_ptr<CostWorkspace> ws;
    Eigen::VectorXd x;
    std::vector<Transform> targets;
};

void label(benchmark::State& state) {
    state.SetLabel(std::string(kScenarios[state.range(0)]) + "/" + std::to_string(state.range(1)));
}

void BM_Evaluate(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    for (auto _ : state) {
        CostBreakdown c = evaluate(*f.model, f.x.data(), *f.ws);
        benchmark::DoNotOptimize(c.total);
    }
    state.counters["evals_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    label(state);
}

void BM_Phase_Path(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    const int n = f.model->samples();
    for (auto _ : state) {
        f.model->path().build(f.x.data(), f.ws->curve);
        for (int k = 0; k < n; ++k) {
            const double u = static_cast<double>(k) / (n - 1);
            Eigen::Vector3d p = f.ws->curve.point(u);
            Eigen::Quaterniond q = f.model->path().orientation_at(u);
            benchmark::DoNotOptimize(p.data());
            benchmark::DoNotOptimize(q.coeffs().data());
        }
    }
    label(state);
}

void BM_Phase_IK(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    const int n = f.model->samples();
    const IkBranch branch = f.model->scenario().branch;
    for (auto _ : state) {
        for (int k = 1; k < n; ++k) {
            Joints reference;
            for (int j = 0; j < kArmJoints; ++j)
                reference[j] = f.ws->joints(j, k - 1);
            IkNearest q = f.model->ik().solve_nearest(f.targets[k], reference, branch);
            benchmark::DoNotOptimize(q.joints.data());
        }
    }
    label(state);
}

void BM_Phase_KinematicsJacobian(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    const int n = f.model->samples();
    for (auto _ : state) {
        for (int k = 0; k < n; ++k) {
            forward_kinematics(f.model->robot(), f.ws->joints.col(k).data(), f.ws->kinematics);
            compute_jacobian(f.model->robot(), f.ws->kinematics);
            benchmark::DoNotOptimize(manipulability(f.ws->kinematics));
        }
    }
    label(state);
}

// What the cost runs since issue 18: the frames without the flange from the joints' cosines and
// sines (which the IK hands on), |det J| in closed form.
void BM_Phase_KinematicsManipulability(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    const int n = f.model->samples();
    const SphericalWristManipulability manipulability(f.model->robot());
    std::vector<JointCosSin> trig(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        Joints q;
        for (int j = 0; j < kArmJoints; ++j)
            q[j] = f.ws->joints(j, k);
        trig[static_cast<std::size_t>(k)] = JointCosSin::of(q);
    }
    for (auto _ : state) {
        for (int k = 0; k < n; ++k) {
            forward_kinematics_frames(f.model->robot(), trig[static_cast<std::size_t>(k)],
                                      f.ws->kinematics);
            benchmark::DoNotOptimize(manipulability(f.ws->kinematics));
        }
    }
    label(state);
}

// The cost's collision pass (broad phase, exact distances, sweep) over the stored sphere centres.
void BM_Phase_CollisionPass(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    for (auto _ : state)
        benchmark::DoNotOptimize(collision_criteria(*f.model, *f.ws).obstacle);
    label(state);
}

void BM_Phase_Collision(benchmark::State& state) {
    // configuration_clearance = FK + clearance; FK alone is subtracted in docs/benchmarks.md.
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    const int n = f.model->samples();
    for (auto _ : state) {
        for (int k = 0; k < n; ++k) {
            benchmark::DoNotOptimize(
                configuration_clearance(*f.model, f.ws->joints.col(k).data(), *f.ws));
        }
    }
    label(state);
}

void BM_Phase_ForwardKinematicsOnly(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    const int n = f.model->samples();
    for (auto _ : state) {
        for (int k = 0; k < n; ++k) {
            forward_kinematics(f.model->robot(), f.ws->joints.col(k).data(), f.ws->kinematics);
            benchmark::DoNotOptimize(f.ws->kinematics.flange.translation.data());
        }
    }
    label(state);
}

// The timing the cost runs (kCostAccelerationCheck: the time the export keeps, issue 7).
void BM_Phase_Timing(benchmark::State& state) {
    Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    std::vector<double> vmax, amax;
    for (const auto& l : f.model->robot().limits()) {
        vmax.push_back(l.velocity);
        amax.push_back(l.acceleration);
    }
    const Eigen::MatrixXd joints = f.ws->joints;
    for (auto _ : state) {
        benchmark::DoNotOptimize(time_parameterize(joints, vmax.data(), amax.data(), f.ws->timing,
                                                   kCostAccelerationCheck));
    }
    label(state);
}

void scenario_args(benchmark::internal::Benchmark* b) {
    for (int s = 0; s < 3; ++s) {
        for (int n : {64, 128})
            b->Args({s, n});
    }
}

BENCHMARK(BM_Evaluate)->Apply(scenario_args);
BENCHMARK(BM_Phase_Path)->Apply(scenario_args);
BENCHMARK(BM_Phase_IK)->Apply(scenario_args);
BENCHMARK(BM_Phase_KinematicsJacobian)->Apply(scenario_args);
BENCHMARK(BM_Phase_ForwardKinematicsOnly)->Apply(scenario_args);
BENCHMARK(BM_Phase_Collision)->Apply(scenario_args);
BENCHMARK(BM_Phase_KinematicsManipulability)->Apply(scenario_args);
BENCHMARK(BM_Phase_CollisionPass)->Apply(scenario_args);
BENCHMARK(BM_Phase_Timing)->Apply(scenario_args);

}  // namespace

BENCHMARK_MAIN();
