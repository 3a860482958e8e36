// The ask/tell protocol of the GA, PSO and SA engines: independence from the order and grouping
// of tells, re-asking, unknown and repeated ids, NaN costs, the history, batch sizes, elitism and
// the initial guess.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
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

}  // namespace
}  // namespace trajswarm
