// GA, PSO and SA on the standard test functions: the tolerance each reaches within a budget over
// five seeds, the best point near the known minimiser, and one seed giving one run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "optimizer_test_support.hpp"
#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {
namespace {

using namespace test;  // sphere, rosenbrock, rastrigin, box, drive, expect_same_run

// ---------------------------------------------------------------------------------------------
// Convergence. Each case runs seeds 1..5 and asserts both the median and the worst final best,
// with about an order of magnitude of margin over what the engines reach at this budget. The
// optimum of all three functions is 0 (sphere and Rastrigin at 0, Rosenbrock at (1, ..., 1)).

struct ConvergenceCase {
    std::string algorithm;
    std::string function;
    std::size_t dimension;
    double low;
    double high;
    std::uint64_t evaluations;
    AlgorithmParameters overrides;
    double median_tolerance;
    double worst_tolerance;
};

class ConvergenceTest : public ::testing::TestWithParam<ConvergenceCase> {};

TEST_P(ConvergenceTest, ReachesStatedToleranceWithinBudget) {
    const ConvergenceCase& c = GetParam();
    const CostFunction cost = c.function == "sphere"       ? CostFunction(sphere)
                              : c.function == "rosenbrock" ? CostFunction(rosenbrock)
                                                           : CostFunction(rastrigin);
    std::vector<double> finals;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        auto optimizer =
            make_optimizer(c.algorithm, box(c.dimension, c.low, c.high), seed, c.overrides);
        const DriveResult drove = drive(*optimizer, cost, c.evaluations);
        EXPECT_EQ(drove.out_of_bounds, 0u);
        // The reported best is consistent with the function itself.
        ASSERT_EQ(optimizer->best().x.size(), c.dimension);
        EXPECT_EQ(optimizer->best().cost, cost(optimizer->best().x));
        EXPECT_EQ(optimizer->history().back().best_cost, optimizer->best().cost);
        finals.push_back(optimizer->best().cost);
    }
    std::sort(finals.begin(), finals.end());
    EXPECT_LT(finals[2], c.median_tolerance) << "median of 5 seeds";
    EXPECT_LT(finals[4], c.worst_tolerance) << "worst of 5 seeds";
}

// SA is a single annealing chain: on Rosenbrock 4-D some seeds settle in the local minimum near
// (-1, 1, 1, 1) (f ~ 3.70), and on Rastrigin it ends a few local minima (each ~1) away from the
// optimum, still far below the ~80 of a random point. The tolerances say so.
INSTANTIATE_TEST_SUITE_P(
    Engines, ConvergenceTest,
    ::testing::Values(ConvergenceCase{"ga", "sphere", 10, -5, 5, 40000, {}, 1e-5, 1e-5},
                      ConvergenceCase{"pso", "sphere", 10, -5, 5, 40000, {}, 1e-20, 1e-20},
                      ConvergenceCase{"sa", "sphere", 10, -5, 5, 40000, {}, 1e-8, 1e-8},
                      ConvergenceCase{
                          "ga", "rosenbrock", 4, -5, 5, 100000, {{"crossover", 2}}, 0.1, 0.1},
                      ConvergenceCase{"pso", "rosenbrock", 4, -5, 5, 100000, {}, 1e-2, 1e-2},
                      ConvergenceCase{"sa", "rosenbrock", 4, -5, 5, 100000, {}, 1e-4, 4.0},
                      ConvergenceCase{"ga", "rastrigin", 5, -5.12, 5.12, 40000, {}, 1e-6, 1e-6},
                      ConvergenceCase{"pso", "rastrigin", 5, -5.12, 5.12, 40000, {}, 1e-6, 1e-6},
                      ConvergenceCase{"sa", "rastrigin", 5, -5.12, 5.12, 40000, {}, 8.0, 20.0}),
    [](const ::testing::TestParamInfo<ConvergenceCase>& info) {
        return info.param.algorithm + "_" + info.param.function;
    });

TEST(Convergence, BestPointIsNearTheKnownMinimiser) {
    for (const std::string& algorithm : kAlgorithms) {
        auto optimizer = make_optimizer(algorithm, box(10, -5, 5), 7);
        drive(*optimizer, sphere, 40000);
        for (double coordinate : optimizer->best().x) {
            EXPECT_LT(std::fabs(coordinate), 3e-3) << algorithm;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Seeds.

TEST(Seeds, SameSeedSameRunDifferentSeedDifferentRun) {
    for (const std::string& algorithm : kAlgorithms) {
        SCOPED_TRACE(algorithm);
        auto a = make_optimizer(algorithm, box(5, -5.12, 5.12), 1234);
        auto b = make_optimizer(algorithm, box(5, -5.12, 5.12), 1234);
        auto c = make_optimizer(algorithm, box(5, -5.12, 5.12), 1235);
        drive(*a, rastrigin, 3000);
        drive(*b, rastrigin, 3000);
        drive(*c, rastrigin, 3000);
        expect_same_run(*a, *b);
        EXPECT_NE(a->best().x, c->best().x);
        EXPECT_NE(a->serialize(), c->serialize());
    }
}

}  // namespace
}  // namespace trajswarm
