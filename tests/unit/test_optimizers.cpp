// GA, PSO and SA ask/tell engines: convergence on standard test functions, independence from tell
// order, bit-identical snapshots, bound handling, parameter validation, and the PRNG underneath.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/core/random.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/algorithms/genetic_algorithm.hpp"
#include "trajswarm/optim/algorithms/particle_swarm.hpp"
#include "trajswarm/optim/algorithms/simulated_annealing.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {
namespace {

using namespace test;  // sphere, rosenbrock, rastrigin, box: test_functions.hpp

using CostFunction = std::function<double(const std::vector<double>&)>;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool bitwise_equal(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

bool within_bounds(const std::vector<double>& x, const Bounds& bounds) {
    if (x.size() != bounds.dimension()) {
        return false;
    }
    for (std::size_t d = 0; d < x.size(); ++d) {
        if (!(x[d] >= bounds.lower[d] && x[d] <= bounds.upper[d])) {
            return false;
        }
    }
    return true;
}

// Plain sequential driver: ask, evaluate in order, tell everything at once. Checks the bounds of
// every candidate it is given and counts violations.
struct DriveResult {
    std::size_t candidates = 0;
    std::size_t out_of_bounds = 0;
};

DriveResult drive(Optimizer& optimizer, const CostFunction& cost, std::uint64_t max_evaluations,
                  std::uint64_t max_iterations = 0) {
    DriveResult result;
    while (optimizer.evaluations() < max_evaluations &&
           (max_iterations == 0 || optimizer.iteration() < max_iterations)) {
        const std::vector<Candidate> batch = optimizer.ask();
        if (batch.empty()) {
            break;
        }
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        for (const Candidate& candidate : batch) {
            ++result.candidates;
            if (!within_bounds(candidate.x, optimizer.bounds())) {
                ++result.out_of_bounds;
            }
            ids.push_back(candidate.id);
            costs.push_back(cost(candidate.x));
        }
        optimizer.tell(ids, costs);
    }
    return result;
}

void expect_same_run(const Optimizer& a, const Optimizer& b) {
    ASSERT_EQ(a.iteration(), b.iteration());
    EXPECT_EQ(a.evaluations(), b.evaluations());
    EXPECT_TRUE(bitwise_equal(a.best().cost, b.best().cost))
        << a.best().cost << " vs " << b.best().cost;
    ASSERT_EQ(a.best().x.size(), b.best().x.size());
    for (std::size_t d = 0; d < a.best().x.size(); ++d) {
        EXPECT_TRUE(bitwise_equal(a.best().x[d], b.best().x[d])) << "coordinate " << d;
    }
    ASSERT_EQ(a.history().size(), b.history().size());
    for (std::size_t i = 0; i < a.history().size(); ++i) {
        const IterationRecord& ra = a.history()[i];
        const IterationRecord& rb = b.history()[i];
        EXPECT_EQ(ra.iteration, rb.iteration);
        EXPECT_EQ(ra.evaluations, rb.evaluations);
        EXPECT_TRUE(bitwise_equal(ra.best_cost, rb.best_cost)) << "history " << i;
        EXPECT_TRUE(bitwise_equal(ra.mean_cost, rb.mean_cost)) << "history " << i;
    }
    EXPECT_EQ(a.serialize(), b.serialize());
}

void expect_error_mentioning(const std::function<void()>& action, const std::string& needle) {
    try {
        action();
        ADD_FAILURE() << "expected an Error mentioning '" << needle << "'";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find(needle), std::string::npos)
            << "message: " << error.what() << " (expected to mention '" << needle << "')";
    }
}

const std::vector<std::string> kAlgorithms = {"ga", "pso", "sa"};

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
// Protocol.

TEST(Protocol, ShuffledPartialAndDuplicatedTellsGiveTheSameRun) {
    for (const std::string& algorithm : kAlgorithms) {
        SCOPED_TRACE(algorithm);
        auto in_order = make_optimizer(algorithm, box(6, -5.12, 5.12), 11);
        auto shuffled = make_optimizer(algorithm, box(6, -5.12, 5.12), 11);
        Random shuffler(99);
        for (int iteration = 0; iteration < 30; ++iteration) {
            drive(*in_order, rastrigin, ~0ULL, in_order->iteration() + 1);

            std::vector<Candidate> batch = shuffled->ask();
            // Fisher-Yates with our own generator, then tell in three parts.
            for (std::size_t i = batch.size(); i > 1; --i) {
                std::swap(batch[i - 1], batch[shuffler.below(i)]);
            }
            const std::size_t third = batch.size() / 3;
            std::vector<std::uint64_t> ids;
            std::vector<double> costs;
            for (std::size_t i = 0; i < batch.size(); ++i) {
                ids.push_back(batch[i].id);
                costs.push_back(rastrigin(batch[i].x));
                if (i + 1 == third || i + 1 == 2 * third) {
                    shuffled->tell(ids, costs);
                    // A repeat with a different cost is ignored.
                    shuffled->tell({ids.front()}, {-1e9});
                    // ask() now hands out exactly the untold rest.
                    EXPECT_EQ(shuffled->ask().size(), batch.size() - i - 1);
                    ids.clear();
                    costs.clear();
                }
            }
            shuffled->tell(ids, costs);
            ASSERT_EQ(shuffled->iteration(), in_order->iteration());
        }
        expect_same_run(*in_order, *shuffled);
    }
}

TEST(Protocol, AskTwiceReturnsTheSamePendingBatch) {
    for (const std::string& algorithm : kAlgorithms) {
        auto optimizer = make_optimizer(algorithm, box(3, -1, 1), 5);
        drive(*optimizer, sphere, ~0ULL, 2);
        const std::vector<Candidate> first = optimizer->ask();
        const std::vector<Candidate> second = optimizer->ask();
        ASSERT_EQ(first.size(), second.size()) << algorithm;
        ASSERT_FALSE(first.empty());
        for (std::size_t i = 0; i < first.size(); ++i) {
            EXPECT_EQ(first[i].id, second[i].id);
            EXPECT_EQ(first[i].x, second[i].x);
        }
        EXPECT_EQ(optimizer->iteration(), 2u);
    }
}

TEST(Protocol, AskIntoAReusedBatchGivesTheSameRun) {
    // GA with an odd child count and each crossover; the buffers swap between the engine's
    // proposal and pending sets, so a stale coordinate would show up as a different candidate.
    const std::vector<std::pair<std::string, AlgorithmParameters>> cases = {
        {"ga", {}},
        {"ga", {{"population", 9}, {"elites", 2}, {"crossover", 0}}},
        {"ga", {{"population", 9}, {"elites", 2}, {"crossover", 2}}},
        {"pso", {}},
        {"sa", {}}};
    for (const auto& [algorithm, overrides] : cases) {
        SCOPED_TRACE(algorithm);
        auto returned = make_optimizer(algorithm, box(5, -5.12, 5.12), 21, overrides);
        auto filled = make_optimizer(algorithm, box(5, -5.12, 5.12), 21, overrides);
        returned->set_initial_guess({1, 2, 3, 4, 5});
        filled->set_initial_guess({1, 2, 3, 4, 5});
        std::vector<Candidate> batch(3, Candidate{7, {9.0}});  // stale content to overwrite
        for (int iteration = 0; iteration < 40; ++iteration) {
            const std::vector<Candidate> expected = returned->ask();
            filled->ask(batch);
            ASSERT_EQ(batch.size(), expected.size());
            for (std::size_t i = 0; i < batch.size(); ++i) {
                ASSERT_EQ(batch[i].id, expected[i].id);
                ASSERT_EQ(batch[i].x, expected[i].x);
            }
            std::vector<std::uint64_t> ids;
            std::vector<double> costs;
            for (const Candidate& candidate : expected) {
                ids.push_back(candidate.id);
                costs.push_back(rastrigin(candidate.x));
            }
            returned->tell(ids, costs);
            // The filled engine hears the first half, re-asks into the same vector for the rest.
            const std::size_t half = ids.size() / 2;
            filled->tell({ids.begin(), ids.begin() + half}, {costs.begin(), costs.begin() + half});
            if (half > 0) {
                filled->ask(batch);
                ASSERT_EQ(batch.size(), ids.size() - half);
                EXPECT_EQ(batch.front().id, ids[half]);
                EXPECT_EQ(batch.front().x, expected[half].x);
            }
            filled->tell({ids.begin() + half, ids.end()}, {costs.begin() + half, costs.end()});
        }
        expect_same_run(*returned, *filled);
    }
}

TEST(Protocol, IdsAreUniqueAndUnknownIdsThrowWithoutSideEffects) {
    auto optimizer = make_optimizer("ga", box(3, -1, 1), 5);
    EXPECT_THROW(optimizer->tell({0}, {1.0}), Error);  // nothing asked yet
    const std::vector<Candidate> batch = optimizer->ask();
    const std::vector<std::uint8_t> before = optimizer->serialize();
    expect_error_mentioning(
        [&] {
            optimizer->tell({batch[0].id, batch.back().id + 1}, {1.0, 2.0});
        },
        std::to_string(batch.back().id + 1));
    EXPECT_EQ(optimizer->serialize(), before);  // not even the valid id was applied
    EXPECT_THROW(optimizer->tell({batch[0].id}, {1.0, 2.0}), Error);  // size mismatch

    drive(*optimizer, sphere, ~0ULL, 3);
    const std::vector<Candidate> next = optimizer->ask();
    EXPECT_GT(next.front().id, batch.back().id);
    const std::uint64_t evaluations = optimizer->evaluations();
    optimizer->tell({batch[0].id}, {-5.0});  // late answer from iteration 1: ignored
    EXPECT_EQ(optimizer->evaluations(), evaluations);
    EXPECT_GE(optimizer->best().cost, 0.0);
}

TEST(Protocol, NanCostsCountAsInfinity) {
    // Half of the box is "infeasible" (NaN). The best must come from the feasible half, and the
    // run must equal one where the same points are told +inf.
    const CostFunction with_nan = [](const std::vector<double>& x) {
        return x[0] > 0.0 ? std::numeric_limits<double>::quiet_NaN() : sphere(x);
    };
    const CostFunction with_inf = [](const std::vector<double>& x) {
        return x[0] > 0.0 ? kInf : sphere(x);
    };
    for (const std::string& algorithm : kAlgorithms) {
        SCOPED_TRACE(algorithm);
        auto a = make_optimizer(algorithm, box(4, -3, 3), 21);
        auto b = make_optimizer(algorithm, box(4, -3, 3), 21);
        drive(*a, with_nan, 3000);
        drive(*b, with_inf, 3000);
        expect_same_run(*a, *b);
        EXPECT_LE(a->best().x[0], 0.0);
        EXPECT_TRUE(std::isfinite(a->best().cost));
        for (const IterationRecord& record : a->history()) {
            EXPECT_FALSE(std::isnan(record.mean_cost));
        }
    }
}

TEST(Protocol, HistoryRecordsEveryIteration) {
    for (const std::string& algorithm : kAlgorithms) {
        SCOPED_TRACE(algorithm);
        auto optimizer = make_optimizer(algorithm, box(5, -2, 2), 3);
        std::uint64_t evaluations = 0;
        double previous_best = kInf;
        for (std::uint64_t iteration = 1; iteration <= 20; ++iteration) {
            const std::vector<Candidate> batch = optimizer->ask();
            std::vector<std::uint64_t> ids;
            std::vector<double> costs;
            double batch_sum = 0.0;
            double batch_min = kInf;
            for (const Candidate& candidate : batch) {
                ids.push_back(candidate.id);
                costs.push_back(sphere(candidate.x));
                batch_sum += costs.back();
                batch_min = std::min(batch_min, costs.back());
            }
            optimizer->tell(ids, costs);
            evaluations += batch.size();
            const IterationRecord& record = optimizer->history().back();
            EXPECT_EQ(record.iteration, iteration);
            EXPECT_EQ(record.evaluations, evaluations);
            EXPECT_EQ(record.best_cost, std::min(previous_best, batch_min));
            previous_best = record.best_cost;
            // PSO and SA average exactly the batch; the GA's first population is the batch.
            if (algorithm != "ga" || iteration == 1) {
                EXPECT_DOUBLE_EQ(record.mean_cost, batch_sum / static_cast<double>(batch.size()));
            }
        }
        EXPECT_EQ(optimizer->history().size(), 20u);
        EXPECT_EQ(optimizer->evaluations(), evaluations);
    }
}

TEST(Protocol, BatchSizesFollowTheParameters) {
    auto ga = make_optimizer("ga", box(2, 0, 1), 1, {{"population", 10}, {"elites", 3}});
    EXPECT_EQ(ga->ask().size(), 10u);
    drive(*ga, sphere, ~0ULL, 1);
    EXPECT_EQ(ga->ask().size(), 7u);  // elites are not re-evaluated
    auto pso = make_optimizer("pso", box(2, 0, 1), 1, {{"swarm_size", 9}});
    EXPECT_EQ(pso->ask().size(), 9u);
    auto sa = make_optimizer("sa", box(2, 0, 1), 1, {{"neighbours", 5}});
    EXPECT_EQ(sa->ask().size(), 1u);  // the start point
    drive(*sa, sphere, ~0ULL, 1);
    EXPECT_EQ(sa->ask().size(), 5u);
}

TEST(Protocol, GaElitesSurviveUnchanged) {
    // Track the population's costs from the outside: the 2 cheapest (ties: lower index) carry
    // over in front of the children. The history mean must be the mean of exactly that set.
    GeneticAlgorithm::Parameters parameters;
    parameters.population = 12;
    parameters.elites = 2;
    GeneticAlgorithm ga(box(3, -1, 1), 8, parameters);
    std::vector<double> population;
    for (int iteration = 1; iteration <= 8; ++iteration) {
        const std::vector<Candidate> batch = ga.ask();
        ASSERT_EQ(batch.size(), iteration == 1 ? 12u : 10u);
        std::vector<double> next;
        if (iteration > 1) {
            std::vector<std::size_t> order(population.size());
            for (std::size_t i = 0; i < order.size(); ++i) {
                order[i] = i;
            }
            std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
                return population[a] < population[b];
            });
            next = {population[order[0]], population[order[1]]};
        }
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        for (const Candidate& child : batch) {
            ids.push_back(child.id);
            // From iteration 5 on every child is worse than anything seen before.
            costs.push_back(iteration >= 5 ? 1e9 : rastrigin(child.x));
            next.push_back(costs.back());
        }
        const BestPoint best_before = ga.best();
        ga.tell(ids, costs);
        population = next;
        double sum = 0.0;
        for (double cost : population) {
            sum += cost;
        }
        EXPECT_DOUBLE_EQ(ga.history().back().mean_cost, sum / 12.0) << iteration;
        if (iteration >= 5) {
            EXPECT_EQ(ga.best().x, best_before.x);  // the elite itself, not re-evaluated
            EXPECT_EQ(ga.best().cost, best_before.cost);
        }
    }
}

TEST(Protocol, InitialGuessIsUsed) {
    const std::vector<double> guess = {0.25, -0.5, 0.75};
    for (const std::string& algorithm : kAlgorithms) {
        SCOPED_TRACE(algorithm);
        auto optimizer = make_optimizer(algorithm, box(3, -1, 1), 4);
        optimizer->set_initial_guess(guess);
        const std::vector<Candidate> first = optimizer->ask();
        EXPECT_EQ(first.front().x, guess);
        if (algorithm == "sa") {
            EXPECT_EQ(first.size(), 1u);
        }
        // The rest of the population is unchanged by the guess (same seed, same draws).
        auto plain = make_optimizer(algorithm, box(3, -1, 1), 4);
        const std::vector<Candidate> unguessed = plain->ask();
        for (std::size_t i = 1; i < first.size(); ++i) {
            EXPECT_EQ(first[i].x, unguessed[i].x);
        }
        EXPECT_THROW(optimizer->set_initial_guess(guess), Error);  // after ask()
    }
    auto optimizer = make_optimizer("pso", box(3, -1, 1), 4);
    expect_error_mentioning([&] { optimizer->set_initial_guess({0.0, 2.0, 0.0}); }, "x[1]");
    expect_error_mentioning([&] { optimizer->set_initial_guess({0.0, 0.0}); }, "2 coordinates");
}

TEST(Protocol, GuessAtTheOptimumIsKept) {
    for (const std::string& algorithm : kAlgorithms) {
        auto optimizer = make_optimizer(algorithm, box(4, -5, 5), 2);
        optimizer->set_initial_guess({0.0, 0.0, 0.0, 0.0});
        drive(*optimizer, sphere, 2000);
        EXPECT_EQ(optimizer->best().cost, 0.0) << algorithm;
        EXPECT_EQ(optimizer->history().front().best_cost, 0.0) << algorithm;
    }
}

// ---------------------------------------------------------------------------------------------
// Snapshots.

TEST(Snapshot, RestoredEngineContinuesBitIdentically) {
    const std::vector<AlgorithmParameters> ga_variants = {
        {}, {{"selection", 1}, {"crossover", 0}}, {{"selection", 2}, {"crossover", 2}}};
    struct Variant {
        std::string algorithm;
        AlgorithmParameters overrides;
    };
    std::vector<Variant> variants;
    for (const auto& overrides : ga_variants) {
        variants.push_back({"ga", overrides});
    }
    variants.push_back({"pso", {}});
    variants.push_back({"pso", {{"topology", 1}}});
    variants.push_back({"sa", {}});
    variants.push_back({"sa", {{"initial_temperature", 5}}});
    for (const Variant& variant : variants) {
        SCOPED_TRACE(variant.algorithm + " variant");
        auto uninterrupted =
            make_optimizer(variant.algorithm, box(5, -5.12, 5.12), 17, variant.overrides);
        uninterrupted->set_initial_guess({1, 1, 1, 1, 1});
        drive(*uninterrupted, rastrigin, ~0ULL, 40);

        auto first_half =
            make_optimizer(variant.algorithm, box(5, -5.12, 5.12), 17, variant.overrides);
        first_half->set_initial_guess({1, 1, 1, 1, 1});
        drive(*first_half, rastrigin, ~0ULL, 13);
        // Also snapshot with a pending, partially told batch.
        const std::vector<Candidate> pending = first_half->ask();
        first_half->tell({pending[0].id}, {rastrigin(pending[0].x)});
        const std::vector<std::uint8_t> snapshot = first_half->serialize();
        first_half.reset();

        std::unique_ptr<Optimizer> restored = Optimizer::restore(snapshot);
        EXPECT_EQ(restored->serialize(), snapshot);
        EXPECT_EQ(restored->name(), variant.algorithm);
        EXPECT_EQ(restored->parameters(),
                  make_optimizer(variant.algorithm, box(5, -5.12, 5.12), 17, variant.overrides)
                      ->parameters());
        const std::vector<Candidate> rest = restored->ask();
        ASSERT_EQ(rest.size(), pending.size() - 1);
        EXPECT_EQ(rest.front().id, pending[1].id);
        drive(*restored, rastrigin, ~0ULL, 40);
        expect_same_run(*uninterrupted, *restored);
    }
}

TEST(Snapshot, CorruptSnapshotsAreRejected) {
    auto optimizer = make_optimizer("pso", box(3, -1, 1), 1);
    drive(*optimizer, sphere, ~0ULL, 3);
    std::vector<std::uint8_t> snapshot = optimizer->serialize();
    std::vector<std::uint8_t> truncated(snapshot.begin(), snapshot.end() - 5);
    EXPECT_THROW(Optimizer::restore(truncated), Error);
    std::vector<std::uint8_t> extended = snapshot;
    extended.push_back(0);
    EXPECT_THROW(Optimizer::restore(extended), Error);
    std::vector<std::uint8_t> wrong_magic = snapshot;
    wrong_magic[0] ^= 0xff;
    expect_error_mentioning([&] { Optimizer::restore(wrong_magic); }, "not a trajswarm");
    EXPECT_THROW(Optimizer::restore({}), Error);
}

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

// ---------------------------------------------------------------------------------------------
// Random.

std::uint64_t reference_rotl(std::uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
}

TEST(Random, MatchesTheReferenceGenerators) {
    // splitmix64 from state 0: published first outputs.
    Random seeded(0);
    ByteWriter writer;
    seeded.write(writer);
    ByteReader reader(writer.bytes());
    EXPECT_EQ(reader.read_u64(), 0xe220a8397b1dcdafULL);
    EXPECT_EQ(reader.read_u64(), 0x6e789e6aa1b965f4ULL);
    EXPECT_EQ(reader.read_u64(), 0x06c45d188009454fULL);

    // xoshiro256** from state {1, 2, 3, 4} against a transcription of the reference C code.
    ByteWriter state;
    for (std::uint64_t word : {1ULL, 2ULL, 3ULL, 4ULL}) {
        state.write_u64(word);
    }
    state.write_u8(0);
    state.write_f64(0.0);
    ByteReader state_reader(state.bytes());
    Random generator;
    generator.read(state_reader);
    std::uint64_t s[4] = {1, 2, 3, 4};
    const auto reference_next = [&s] {
        const std::uint64_t result = reference_rotl(s[1] * 5, 7) * 9;
        const std::uint64_t t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = reference_rotl(s[3], 45);
        return result;
    };
    EXPECT_EQ(reference_next(), 11520u);  // rotl(2 * 5, 7) * 9, by hand
    EXPECT_EQ(generator.next_u64(), 11520u);
    for (int i = 0; i < 1000; ++i) {
        ASSERT_EQ(generator.next_u64(), reference_next()) << i;
    }
}

TEST(Random, VariatesHaveTheRightMoments) {
    Random random(2024);
    const int n = 400000;
    double sum = 0.0, sum2 = 0.0, sum4 = 0.0, uniform_sum = 0.0, uniform_sum2 = 0.0;
    std::vector<int> bins(7, 0);
    for (int i = 0; i < n; ++i) {
        const double z = random.normal();
        sum += z;
        sum2 += z * z;
        sum4 += z * z * z * z;
        const double u = random.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        uniform_sum += u;
        uniform_sum2 += u * u;
        ++bins[random.below(7)];
        const double ranged = random.uniform(-2.0, 3.0);
        ASSERT_GE(ranged, -2.0);
        ASSERT_LT(ranged, 3.0);
    }
    EXPECT_NEAR(sum / n, 0.0, 0.01);
    EXPECT_NEAR(sum2 / n, 1.0, 0.01);
    EXPECT_NEAR(sum4 / n, 3.0, 0.06);
    EXPECT_NEAR(uniform_sum / n, 0.5, 0.003);
    EXPECT_NEAR(uniform_sum2 / n, 1.0 / 3.0, 0.003);
    double chi2 = 0.0;
    for (int count : bins) {
        const double expected = n / 7.0;
        chi2 += (count - expected) * (count - expected) / expected;
    }
    EXPECT_LT(chi2, 22.5);  // 6 degrees of freedom, p = 0.001
    EXPECT_EQ(random.uniform(4.0, 4.0), 4.0);
    EXPECT_EQ(random.below(1), 0u);
}

TEST(Random, PortableElementaryFunctionsAgreeWithLibm) {
    Random random(5);
    auto ulps = [](double a, double b) {
        return std::fabs(a - b) / (std::nextafter(std::fabs(b), kInf) - std::fabs(b));
    };
    for (int i = 0; i < 100000; ++i) {
        const double x =
            std::ldexp(1.0 + random.uniform(), static_cast<int>(random.below(2000)) - 1000);
        ASSERT_LE(ulps(portable_log(x), std::log(x)), 4.0) << x;
        const double y = random.uniform(-700.0, 700.0);
        ASSERT_LE(ulps(portable_exp(y), std::exp(y)), 1.0) << y;  // fdlibm's bound
        const double b = random.uniform(0.0, 10.0);
        const double e = random.uniform(-3.0, 3.0);
        ASSERT_LE(ulps(portable_pow(b, e), std::pow(b, e)), 64.0) << b << "^" << e;
    }
    EXPECT_EQ(portable_log(1.0), 0.0);
    EXPECT_EQ(portable_log(0.0), -kInf);
    EXPECT_TRUE(std::isnan(portable_log(-1.0)));
    EXPECT_EQ(portable_exp(0.0), 1.0);
    EXPECT_EQ(portable_exp(-800.0), 0.0);
    EXPECT_EQ(portable_exp(800.0), kInf);
    EXPECT_EQ(portable_pow(0.0, 0.5), 0.0);
    EXPECT_EQ(portable_pow(3.0, 0.0), 1.0);
}

TEST(Random, NormalsEqualSuccessiveNormalCalls) {
    // Counts around the chunk of 16 pairs, odd and even, starting with and without a spare.
    for (const std::size_t count : {0, 1, 2, 3, 31, 32, 33, 34, 100}) {
        for (const bool spare : {false, true}) {
            Random bulk(123 + count);
            Random single(123 + count);
            if (spare) {
                EXPECT_TRUE(bitwise_equal(bulk.normal(), single.normal()));
            }
            std::vector<double> values(count + 1, -7.0);
            bulk.normals(values.data(), count);
            for (std::size_t i = 0; i < count; ++i) {
                ASSERT_TRUE(bitwise_equal(values[i], single.normal())) << count << " " << i;
            }
            EXPECT_EQ(values[count], -7.0);  // nothing written past count
            EXPECT_TRUE(bulk == single) << count;
            EXPECT_TRUE(bitwise_equal(bulk.normal(), single.normal()));
        }
    }
}

TEST(Random, StateRoundTripsThroughBytes) {
    Random original(77);
    original.normal();  // leaves a cached spare variate
    ByteWriter writer;
    original.write(writer);
    ByteReader reader(writer.bytes());
    Random copy;
    copy.read(reader);
    EXPECT_TRUE(copy == original);
    for (int i = 0; i < 100; ++i) {
        ASSERT_TRUE(bitwise_equal(copy.normal(), original.normal()));
    }
}

}  // namespace
}  // namespace trajswarm
