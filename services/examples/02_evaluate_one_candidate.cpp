// Example 02: load a scenario and evaluate one candidate path with the core library.
//
// Where to start with trajswarm's C++ API. A scenario (robot, imposed poses, obstacles, weights)
// becomes an immutable CostModel; each thread that evaluates owns a CostWorkspace (its buffers, so
// evaluate() allocates nothing). A candidate is a decision vector of model.dimension() numbers
// (the free control points and weights of the NURBS path, docs/cost.md); the path model's initial
// guess is the polyline through the imposed poses.
//
//   trajswarm_example_evaluate_one_candidate SCENARIO.yaml
//
// Prints the cost breakdown of the initial guess and of a copy moved towards the middle of the
// search box. Exit codes: 0 done, 2 bad input (the message says what).
#include <cstdio>
#include <exception>
#include <vector>

#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace {

void print_breakdown(const char* label, const trajswarm::CostBreakdown& cost) {
    std::printf("%s: total %.17g, %s\n", label, cost.total,
                cost.feasible ? "feasible" : "infeasible");
    std::printf("  execution time %.4f s, joint distance %.4f rad, tool path %.4f m\n",
                cost.execution_time, cost.joint_distance, cost.cartesian_length);
    std::printf("  min clearance %.4f m, min manipulability %.4g, penalty %.4g\n",
                cost.min_clearance, cost.min_manipulability, cost.penalty);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s SCENARIO.yaml\n", argv[0]);
        return 2;
    }
    try {
        // 1. The problem: read once, shared read-only by every evaluation (and every thread).
        const trajswarm::Scenario scenario = trajswarm::load_scenario(argv[1]);
        const trajswarm::CostModel model(scenario);
        // 2. One workspace per thread.
        trajswarm::CostWorkspace workspace(model);
        // 3. A candidate: the initial guess, then a copy pulled 10% towards the box's middle.
        const Eigen::VectorXd guess = model.path().initial_guess();
        std::vector<double> x(guess.data(), guess.data() + guess.size());
        std::printf("scenario %s: %d decision variables, %d samples\n", argv[1], model.dimension(),
                    model.samples());
        print_breakdown("initial guess", trajswarm::evaluate_checked(model, x, workspace));
        const Eigen::VectorXd& lower = model.path().lower_bounds();
        const Eigen::VectorXd& upper = model.path().upper_bounds();
        for (int i = 0; i < model.dimension(); ++i) {
            x[i] += 0.1 * (0.5 * (lower[i] + upper[i]) - x[i]);
        }
        print_breakdown("moved candidate", trajswarm::evaluate_checked(model, x, workspace));
        return 0;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "error: %s\n", error.what());
        return 2;
    }
}
