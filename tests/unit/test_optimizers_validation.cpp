// Bound handling and validation of the GA, PSO and SA engines: no candidate leaves the box, the
// reflection into it, bad problems, parameters and budgets rejected with a message, the published
// specs, and the stop conditions of a Budget.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "optimizer_test_support.hpp"
#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/algorithms/genetic_algorithm.hpp"
#include "trajswarm/optim/algorithms/particle_swarm.hpp"
#include "trajswarm/optim/algorithms/simulated_annealing.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {
namespace {

using namespace test;  // sphere, rosenbrock, rastrigin, box, drive, expect_same_run

// ---------------------------------------------------------------------------------------------
// Bounds.

TEST(Bounds, NoAskedCandidateLeavesTheBox) {
    // Asymmetric box, one pinned coordinate, and costs that push the search into a corner and
    // beyond it, so that every bound-handling path is exercised.
    const Bounds bounds{{-1.0, 2.0, 0.5, -10.0}, {3.0, 2.0, 0.6, -9.0}};
    const CostFunction corner = [](const std::vector<double>& x) {
        return x[0] + x[1] - x[2] + 0.01 * x[3] * x[3];
    };
    const std::vector<std::pair<std::string, AlgorithmParameters>> engines = {
        {"ga", {{"crossover", 0}}},
        {"ga", {{"crossover", 1}, {"sbx_eta", 0}, {"mutation_sigma", 5}}},
        {"ga", {{"crossover", 2}, {"blx_alpha", 5}, {"mutation_probability", 1}}},
        {"pso", {{"velocity_clamp", 2}, {"c1", 4}, {"c2", 4}}},
        {"pso", {{"topology", 1}}},
        {"sa", {{"initial_step", 1}, {"initial_temperature", 100}, {"cooling", 1}}},
        {"sa", {}},
    };
    for (const auto& [algorithm, overrides] : engines) {
        auto optimizer = make_optimizer(algorithm, bounds, 31, overrides);
        const DriveResult drove = drive(*optimizer, corner, 5000);
        EXPECT_GT(drove.candidates, 4000u) << algorithm;
        EXPECT_EQ(drove.out_of_bounds, 0u) << algorithm;
        EXPECT_EQ(optimizer->best().x[1], 2.0) << algorithm;   // pinned
        EXPECT_LT(optimizer->best().x[0], -0.9) << algorithm;  // pressed onto the lower bound
    }
}

TEST(Bounds, ReflectionStaysInside) {
    EXPECT_EQ(reflect_into_bounds(1.5, 0.0, 1.0), 0.5);
    EXPECT_EQ(reflect_into_bounds(-0.25, 0.0, 1.0), 0.25);
    EXPECT_EQ(reflect_into_bounds(2.5, 0.0, 1.0), 0.5);  // bounced twice
    EXPECT_EQ(reflect_into_bounds(-3.25, 0.0, 1.0), 0.75);
    EXPECT_EQ(reflect_into_bounds(0.3, 0.0, 1.0), 0.3);
    EXPECT_EQ(reflect_into_bounds(kInf, 0.0, 1.0), 1.0);
    EXPECT_EQ(reflect_into_bounds(-kInf, 0.0, 1.0), 0.0);
    EXPECT_EQ(reflect_into_bounds(std::nan(""), -2.0, 1.0), -2.0);
    EXPECT_EQ(reflect_into_bounds(7.0, 4.0, 4.0), 4.0);
    EXPECT_EQ(reflect_into_bounds(1e308, -1e308, 0.0), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Validation.

TEST(Validation, BadProblemsAndParametersAreRejectedWithAMessage) {
    const Bounds good = box(3, -1, 1);
    expect_error_mentioning(
        [&] {
            make_optimizer("ga", good, 1, {{"population", 0}});
        },
        "population");
    expect_error_mentioning(
        [&] {
            make_optimizer("pso", good, 1, {{"swarm_size", 0}});
        },
        "swarm_size");
    expect_error_mentioning(
        [&] {
            make_optimizer("sa", good, 1, {{"neighbours", 0}});
        },
        "neighbours");
    expect_error_mentioning([&] { make_optimizer("de", good, 1); }, "'de'");
    expect_error_mentioning([&] { make_optimizer("ga", good, 1, {{"popsize", 10}}); }, "popsize");
    expect_error_mentioning(
        [&] {
            make_optimizer("ga", good, 1, {{"crossover_probability", std::nan("")}});
        },
        "crossover_probability");
    expect_error_mentioning([&] { make_optimizer("pso", good, 1, {{"c1", kInf}}); }, "c1");
    expect_error_mentioning(
        [&] {
            make_optimizer("ga", good, 1, {{"population", 40.5}});
        },
        "integer");
    expect_error_mentioning(
        [&] {
            make_optimizer("ga", good, 1, {{"crossover", 3}});
        },
        "crossover");
    expect_error_mentioning([&] { make_optimizer("sa", good, 1, {{"cooling", 1.5}}); }, "cooling");
    expect_error_mentioning(
        [&] {
            make_optimizer("ga", good, 1, {{"population", 4}, {"elites", 4}});
        },
        "elites");
    expect_error_mentioning(
        [&] {
            make_optimizer("ga", good, 1, {{"population", 4}, {"tournament_size", 5}});
        },
        "tournament_size");

    expect_error_mentioning(
        [&] {
            make_optimizer("ga", Bounds{{0, std::nan(""), 0}, {1, 1, 1}}, 1);
        },
        "lower[1]");
    expect_error_mentioning(
        [&] {
            make_optimizer("pso", Bounds{{0, 0}, {1, kInf}}, 1);
        },
        "upper[1]");
    expect_error_mentioning(
        [&] {
            make_optimizer("sa", Bounds{{0, 0, 2}, {1, 1, 1}}, 1);
        },
        "lower[2]");
    expect_error_mentioning([&] { make_optimizer("sa", Bounds{{}, {}}, 1); }, "dimension");
    expect_error_mentioning([&] { make_optimizer("ga", Bounds{{0, 0}, {1}}, 1); }, "upper has 1");
    expect_error_mentioning([&] { make_optimizer("ga", Bounds{{-1e308}, {1e308}}, 1); }, "index 0");
}

TEST(Validation, DefaultsAndSpecsAgree) {
    for (const std::string& algorithm : available_algorithms()) {
        const AlgorithmParameters defaults = default_parameters(algorithm);
        const auto optimizer = make_optimizer(algorithm, box(2, 0, 1), 1);
        const auto resolved = optimizer->parameters();
        ASSERT_EQ(resolved.size(), defaults.size());
        for (const auto& [name, value] : resolved) {
            EXPECT_EQ(defaults.at(name), value) << algorithm << "." << name;
        }
        EXPECT_EQ(parameter_specs(algorithm).size(), defaults.size());
    }
    EXPECT_EQ(default_parameters("ga").at("population"), 40.0);
    EXPECT_EQ(default_parameters("pso").at("inertia_start"), 0.9);
    EXPECT_EQ(default_parameters("pso").at("inertia_end"), 0.4);
    EXPECT_EQ(default_parameters("sa").at("neighbours"), 16.0);
    EXPECT_THROW(default_parameters("nelder-mead"), Error);
    const auto overridden = make_optimizer("ga", box(2, 0, 1), 1, {{"population", 12}});
    EXPECT_EQ(overridden->parameters().front(), std::make_pair(std::string("population"), 12.0));
}

TEST(Validation, BudgetChecks) {
    Budget budget;
    EXPECT_NO_THROW(validate_budget(budget));
    budget.max_wall_seconds = -1.0;
    expect_error_mentioning([&] { validate_budget(budget); }, "max_wall_seconds");
    budget.max_wall_seconds = kInf;
    EXPECT_NO_THROW(validate_budget(budget));
    budget.target_cost = std::nan("");
    expect_error_mentioning([&] { validate_budget(budget); }, "target_cost");
}

TEST(Budget, CheckStopFollowsTheOptimizerState) {
    auto optimizer = make_optimizer("ga", box(2, -1, 1), 1, {{"population", 10}, {"elites", 1}});
    Budget budget;
    EXPECT_EQ(check_stop(budget, *optimizer, 1e9), StopReason::none);  // everything unlimited
    budget.max_wall_seconds = 5.0;
    EXPECT_EQ(check_stop(budget, *optimizer, 4.9), StopReason::none);
    EXPECT_EQ(check_stop(budget, *optimizer, 5.0), StopReason::max_wall_seconds);
    budget = Budget{};
    drive(
        *optimizer, [](const std::vector<double>&) { return 3.0; }, ~0ULL, 4);
    // 10 + 3 * 9 evaluations, improvement only in iteration 1.
    budget.max_evaluations = 37;
    EXPECT_EQ(check_stop(budget, *optimizer, 0), StopReason::max_evaluations);
    budget.max_evaluations = 38;
    EXPECT_EQ(check_stop(budget, *optimizer, 0), StopReason::none);
    budget.max_iterations = 4;
    EXPECT_EQ(check_stop(budget, *optimizer, 0), StopReason::max_iterations);
    budget = Budget{};
    budget.stall_iterations = 3;
    EXPECT_EQ(optimizer->iterations_without_improvement(), 3u);
    EXPECT_EQ(check_stop(budget, *optimizer, 0), StopReason::stall);
    budget.stall_iterations = 4;
    EXPECT_EQ(check_stop(budget, *optimizer, 0), StopReason::none);
    budget.target_cost = 3.0;
    budget.max_iterations = 2;
    EXPECT_EQ(check_stop(budget, *optimizer, 0), StopReason::target_cost);  // success first
    budget.target_cost = 2.9;
    EXPECT_EQ(check_stop(budget, *optimizer, 0), StopReason::max_iterations);
    EXPECT_STREQ(to_string(StopReason::stall), "stall");
}

}  // namespace
}  // namespace trajswarm
