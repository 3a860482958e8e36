// The in-process planner: bit-identical results for 1 and 2 threads, the budget is never
// exceeded, evaluations-to-first-feasible against a serial ask/tell replay, the reported cost
// reproduces under evaluate(), PSO's schedule from the budget and the planner defaults, bad
// options. Feasibility over seeds: test_planner_feasibility_*.cpp.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>

#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/planning/planner.hpp"

using namespace trajswarm;

namespace {

const CostModel& one_obstacle_model() {
    static const Scenario* scenario =
        new Scenario(load_scenario(test::deploy_path("scenarios/one_obstacle.yaml")));
    static const CostModel* model = new CostModel(*scenario);
    return *model;
}

const CostModel& two_obstacles_model() {
    static const Scenario* scenario =
        new Scenario(load_scenario(test::deploy_path("scenarios/two_obstacles.yaml")));
    static const CostModel* model = new CostModel(*scenario);
    return *model;
}

PlanOptions small_run(const std::string& algorithm, std::uint64_t seed, std::size_t threads) {
    PlanOptions o;
    o.algorithm = algorithm;
    o.seed = seed;
    o.threads = threads;
    o.budget.max_evaluations = 1500;
    return o;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof(double)) == 0;
}

}  // namespace

TEST(Planner, OneAndTwoThreadsGiveBitIdenticalResults) {
    const CostModel& model = one_obstacle_model();
    for (const std::string algorithm : {"ga", "pso", "sa"}) {
        const PlanResult one = plan(model, small_run(algorithm, 11, 1));
        const PlanResult two = plan(model, small_run(algorithm, 11, 2));
        EXPECT_EQ(one.threads, 1u);
        EXPECT_EQ(two.threads, 2u);
        EXPECT_TRUE(same_bits(one.cost.total, two.cost.total)) << algorithm;
        EXPECT_TRUE(same_bits(one.best_cost, two.best_cost)) << algorithm;
        EXPECT_EQ(one.x, two.x) << algorithm;
        EXPECT_EQ(one.evaluations, two.evaluations);
        EXPECT_EQ(one.iterations, two.iterations);
        EXPECT_EQ(one.evaluations_to_first_feasible, two.evaluations_to_first_feasible);
        ASSERT_EQ(one.history.size(), two.history.size());
        for (std::size_t i = 0; i < one.history.size(); ++i) {
            EXPECT_TRUE(same_bits(one.history[i].best_cost, two.history[i].best_cost));
            EXPECT_TRUE(same_bits(one.history[i].mean_cost, two.history[i].mean_cost));
        }
        // Another seed gives another run.
        const PlanResult other = plan(model, small_run(algorithm, 12, 2));
        EXPECT_NE(other.x, two.x) << algorithm;
    }
}

TEST(Planner, NeverExceedsTheEvaluationBudget) {
    const CostModel& model = one_obstacle_model();
    // First batch / later batches: ga 40 / 38 (2 elites kept), pso 30 / 30, sa 1 / 16.
    const struct {
        const char* algorithm;
        std::uint64_t budget;
        std::uint64_t expected;
    } cases[] = {{"ga", 1000, 40 + 38 * 25}, {"ga", 40, 40}, {"pso", 1000, 990}, {"pso", 1019, 990},
                 {"sa", 1000, 1 + 16 * 62},  {"sa", 17, 17}};
    for (const auto& c : cases) {
        PlanOptions o = small_run(c.algorithm, 3, 2);
        o.budget.max_evaluations = c.budget;
        const PlanResult r = plan(model, o);
        EXPECT_EQ(r.evaluations, c.expected) << c.algorithm << " " << c.budget;
        EXPECT_LE(r.evaluations, c.budget);
        EXPECT_EQ(r.stop_reason, StopReason::max_evaluations);
        EXPECT_EQ(r.history.back().evaluations, r.evaluations);
    }
}

TEST(Planner, FirstFeasibleCountMatchesASerialReplay) {
    // The initial guess collides, so the first feasible candidate comes later; replay the same
    // engine serially and find it by hand, in candidate-id order.
    const CostModel& model = two_obstacles_model();
    for (const std::string algorithm : {"ga", "pso", "sa"}) {
        PlanOptions o = small_run(algorithm, 5, 2);
        const PlanResult r = plan(model, o);
        ASSERT_GT(r.evaluations_to_first_feasible, 1) << algorithm;

        auto engine = make_optimizer(algorithm, search_bounds(model.path()), o.seed,
                                     resolve_parameters(algorithm, {}, o.budget));
        const Eigen::VectorXd guess = model.path().initial_guess();
        engine->set_initial_guess({guess.data(), guess.data() + guess.size()});
        CostModelEvaluator evaluator(model);
        std::int64_t count = 0, first = -1;
        while (first < 0 && engine->evaluations() < o.budget.max_evaluations) {
            const std::vector<Candidate> batch = engine->ask();
            std::vector<std::uint64_t> ids;
            std::vector<double> costs;
            for (const Candidate& c : batch) {
                ids.push_back(c.id);
                costs.push_back(evaluator.evaluate(c.x));
                ++count;
                if (first < 0 && evaluator.last_breakdown().feasible) {
                    first = count;
                }
            }
            engine->tell(ids, costs);
        }
        EXPECT_EQ(r.evaluations_to_first_feasible, first) << algorithm;
    }
}

TEST(Planner, ReportedCostIsTheScenarioCostOfTheBestVector) {
    const CostModel& model = two_obstacles_model();
    const PlanResult r = plan(model, small_run("pso", 2, 2));
    CostWorkspace ws(model);
    const CostBreakdown again = evaluate_checked(model, r.x, ws);
    EXPECT_TRUE(same_bits(again.total, r.cost.total));
    EXPECT_EQ(again.feasible, r.cost.feasible);
    EXPECT_EQ(again.uncertified_segments, r.cost.uncertified_segments);
    // What the engine ranked is what evaluate() gives.
    EXPECT_TRUE(same_bits(r.best_cost, again.total));
    EXPECT_TRUE(same_bits(r.history.back().best_cost, r.best_cost));
    // Resolved parameters are reported in the documented order.
    ASSERT_FALSE(r.parameters.empty());
    EXPECT_EQ(r.parameters.front().first, "swarm_size");
}

TEST(Planner, StopFlagEndsTheRunWithTheBestOfTheCompletedIterations) {
    const CostModel& model = one_obstacle_model();
    std::atomic<bool> stop{false};
    PlanOptions o = small_run("ga", 3, 2);
    o.stop = &stop;
    std::vector<double> reported;  // the best after every iteration, as a progress display sees it
    const PlanResult r = plan(model, o, [&](const RunProgress& p) {
        reported.push_back(p.best_cost);
        if (p.iteration == 4)
            stop.store(true);
    });
    EXPECT_EQ(r.stop_reason, StopReason::cancelled);
    EXPECT_EQ(r.iterations, 4u);
    ASSERT_EQ(reported.size(), 4u);
    ASSERT_EQ(r.history.size(), 4u);
    EXPECT_LT(r.evaluations, o.budget.max_evaluations);
    // Nothing found is lost: the result is the last best reported, bit for bit.
    EXPECT_TRUE(same_bits(r.best_cost, reported.back()));
    EXPECT_TRUE(same_bits(r.cost.total, reported.back()));
    ASSERT_FALSE(r.x.empty());
}

TEST(Planner, PsoInertiaScheduleFollowsTheBudget) {
    Budget budget;
    budget.max_evaluations = 20000;
    EXPECT_EQ(resolve_parameters("pso", {}, budget).at("max_iterations"), 666);  // 20000 / 30
    EXPECT_EQ(resolve_parameters("pso", {{"swarm_size", 50}}, budget).at("max_iterations"), 400);
    EXPECT_EQ(resolve_parameters("pso", {{"max_iterations", 123}}, budget).at("max_iterations"),
              123);
    budget.max_iterations = 100;
    EXPECT_EQ(resolve_parameters("pso", {}, budget).at("max_iterations"), 100);
    budget.max_evaluations = 0;
    budget.max_iterations = 0;
    budget.stall_iterations = 10;
    EXPECT_EQ(resolve_parameters("pso", {}, budget).at("max_iterations"),
              default_parameters("pso").at("max_iterations"));
    // The planner's own GA choice, and nothing else differs from the engines' defaults.
    AlgorithmParameters ga = default_parameters("ga");
    ga["tournament_size"] = 5;
    EXPECT_EQ(planner_defaults("ga"), ga);
    EXPECT_EQ(planner_defaults("sa"), default_parameters("sa"));
    AlgorithmParameters pso = planner_defaults("pso");
    EXPECT_EQ(pso, default_parameters("pso"));
    // Other algorithms: the planner defaults with the overrides on top.
    EXPECT_EQ(resolve_parameters("ga", {{"population", 60}}, budget).at("population"), 60);
    EXPECT_EQ(resolve_parameters("sa", {}, budget), planner_defaults("sa"));
}

TEST(Planner, CmaPopulationFollowsTheBudget) {
    // max_evaluations / 235 within [14, 42]: 42 at the measured 9,901 and 20,000, the engine's 14
    // for the shipped scenarios at the measured 2,000.
    const auto lambda = [](std::uint64_t evaluations, const AlgorithmParameters& overrides) {
        Budget budget;
        budget.max_evaluations = evaluations;
        return resolve_parameters("cmaes", overrides, budget).at("lambda");
    };
    EXPECT_EQ(lambda(20000, {}), 42);
    EXPECT_EQ(lambda(9901, {}), 42);
    EXPECT_EQ(lambda(9870, {}), 42);
    EXPECT_EQ(lambda(9869, {}), 41);
    EXPECT_EQ(lambda(4000, {}), 17);
    EXPECT_EQ(lambda(2000, {}), 14);
    EXPECT_EQ(lambda(0, {}), 0);  // no max_evaluations: the engine's 4 + floor(3 ln n)
    EXPECT_EQ(lambda(20000, {{"lambda", 0}}), 0);
    EXPECT_EQ(lambda(20000, {{"lambda", 20}}), 20);
    EXPECT_EQ(planner_defaults("cmaes"), default_parameters("cmaes"));
}

TEST(Planner, RejectsBadOptions) {
    const CostModel& model = one_obstacle_model();
    PlanOptions o = small_run("ga", 1, 1);
    o.algorithm = "tabu";
    EXPECT_THROW(plan(model, o), Error);
    o = small_run("ga", 1, 0);
    EXPECT_THROW(plan(model, o), Error);
    o = small_run("ga", 1, 1);
    o.budget.max_evaluations = 39;  // smaller than the first generation
    EXPECT_THROW(plan(model, o), Error);
    o = small_run("ga", 1, 1);
    o.budget = Budget{};  // no limit at all
    EXPECT_THROW(plan(model, o), Error);
    o = small_run("pso", 1, 1);
    o.parameters["inertia"] = 0.5;  // unknown name
    EXPECT_THROW(plan(model, o), Error);
    o = small_run("sa", 1, 1);
    o.parameters["cooling"] = 1.5;  // out of range
    EXPECT_THROW(plan(model, o), Error);
}

// The engine a plan runs: the request's, else the scenario's; a name that is no engine is refused
// with the engines listed, from either side.
TEST(Planner, ChooseAlgorithmPrefersTheRequestThenTheScenario) {
    EXPECT_EQ(choose_algorithm("pso", ""), "pso");
    EXPECT_EQ(choose_algorithm("", "cmaes"), "cmaes");
    EXPECT_EQ(choose_algorithm("sa", "cmaes"), "sa");
    const auto message = [](const std::string& requested, const std::string& scenario) {
        try {
            choose_algorithm(requested, scenario);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string engines = "(known: " + available_algorithm_list() + ")";
    EXPECT_NE(message("tabu", "").find("unknown optimization algorithm 'tabu' " + engines),
              std::string::npos);
    EXPECT_NE(
        message("ga", "tabu").find("the scenario's algorithm 'tabu' is not an engine " + engines),
        std::string::npos);
    EXPECT_NE(message("", "").find("no algorithm"), std::string::npos);
    EXPECT_NE(message("", "").find(engines), std::string::npos);
    for (const std::string& name : available_algorithms()) {
        EXPECT_EQ(choose_algorithm("", name), name);
    }
}
