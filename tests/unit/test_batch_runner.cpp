// In-process batch runner: bit-identical results for any thread count, budgets and cancellation
// stopping where they should, exception propagation, and plausible time accounting.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/batch_runner.hpp"

namespace trajswarm {
namespace {

using test::box;
using test::rastrigin;


// Rastrigin through a per-evaluator workspace, as a real evaluator would hold one; the workspace
// must not leak state between candidates.
class RastriginEvaluator : public CandidateEvaluator {
  public:
    double evaluate(const std::vector<double>& x) override {
        workspace_.resize(x.size());
        for (std::size_t d = 0; d < x.size(); ++d) {
            workspace_[d] = x[d];
        }
        return rastrigin(workspace_);
    }

  private:
    std::vector<double> workspace_;
};

EvaluatorFactory rastrigin_factory() {
    return [] { return std::make_unique<RastriginEvaluator>(); };
}

// Calls a hook with the running number of evaluations (shared over threads) before evaluating.
class HookedEvaluator : public CandidateEvaluator {
  public:
    HookedEvaluator(std::atomic<int>* calls, std::function<void(int)> hook)
        : calls_(calls), hook_(std::move(hook)) {}

    double evaluate(const std::vector<double>& x) override {
        hook_(++*calls_);
        return rastrigin(x);
    }

  private:
    std::atomic<int>* calls_;
    std::function<void(int)> hook_;
};

// Same run as the runner's, without the runner: ask, evaluate in order, tell.
void run_sequentially(Optimizer& optimizer, std::uint64_t iterations) {
    while (optimizer.iteration() < iterations) {
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        for (const Candidate& candidate : optimizer.ask()) {
            ids.push_back(candidate.id);
            costs.push_back(rastrigin(candidate.x));
        }
        optimizer.tell(ids, costs);
    }
}

TEST(BatchRunner, ResultIsBitIdenticalForAnyThreadCount) {
    for (const std::string algorithm : {"ga", "pso", "sa"}) {
        SCOPED_TRACE(algorithm);
        auto reference = make_optimizer(algorithm, box(6, -5.12, 5.12), 42);
        run_sequentially(*reference, 60);
        for (std::size_t threads : {1u, 2u, 4u}) {
            auto optimizer = make_optimizer(algorithm, box(6, -5.12, 5.12), 42);
            BatchRunner runner(threads);
            EXPECT_EQ(runner.thread_count(), threads);
            Budget budget;
            budget.max_iterations = 60;
            const RunResult result = runner.run(*optimizer, budget, rastrigin_factory());
            EXPECT_EQ(result.reason, StopReason::max_iterations);
            EXPECT_EQ(result.iterations, 60u);
            EXPECT_EQ(result.evaluations, reference->evaluations());
            double a = optimizer->best().cost;
            double b = reference->best().cost;
            EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << threads << " threads";
            EXPECT_EQ(optimizer->best().x, reference->best().x);
            EXPECT_EQ(optimizer->serialize(), reference->serialize()) << threads << " threads";
        }
    }
}

TEST(BatchRunner, FactoryIsCalledOncePerThread) {
    int made = 0;
    const EvaluatorFactory counting = [&made] {
        ++made;
        return std::make_unique<RastriginEvaluator>();
    };
    BatchRunner runner(3);
    auto optimizer = make_optimizer("pso", box(2, -1, 1), 1);
    Budget budget;
    budget.max_iterations = 2;
    runner.run(*optimizer, budget, counting);
    EXPECT_EQ(made, 3);
    EXPECT_THROW(
        runner.run(*optimizer, budget, [] { return std::unique_ptr<CandidateEvaluator>(); }),
        Error);
}

TEST(BatchRunner, MaxEvaluationsStopsAtTheFirstIterationBoundaryReachingIt) {
    // GA with 40 members and 2 elites: batches of 40, then 38.
    auto optimizer = make_optimizer("ga", box(4, -5.12, 5.12), 3);
    BatchRunner runner(2);
    Budget budget;
    budget.max_evaluations = 200;
    const RunResult result = runner.run(*optimizer, budget, rastrigin_factory());
    EXPECT_EQ(result.reason, StopReason::max_evaluations);
    EXPECT_EQ(optimizer->evaluations(), 40u + 38u * 5u);  // 192 < 200 <= 230
    EXPECT_EQ(optimizer->iteration(), 6u);
    EXPECT_EQ(result.evaluations, 230u);
    // The budget is on the optimiser's totals: running again stops at once.
    const RunResult again = runner.run(*optimizer, budget, rastrigin_factory());
    EXPECT_EQ(again.reason, StopReason::max_evaluations);
    EXPECT_EQ(again.evaluations, 0u);
    EXPECT_EQ(again.iterations, 0u);
}

TEST(BatchRunner, MaxIterationsAndProgressReports) {
    auto optimizer = make_optimizer("sa", box(3, -5.12, 5.12), 9);
    BatchRunner runner(2);
    Budget budget;
    budget.max_iterations = 25;
    std::vector<RunProgress> reports;
    const RunResult result = runner.run(*optimizer, budget, rastrigin_factory(),
                                        [&](const RunProgress& p) { reports.push_back(p); });
    EXPECT_EQ(result.reason, StopReason::max_iterations);
    EXPECT_EQ(optimizer->iteration(), 25u);
    ASSERT_EQ(reports.size(), 25u);
    for (std::size_t i = 0; i < reports.size(); ++i) {
        EXPECT_EQ(reports[i].iteration, i + 1);
        EXPECT_EQ(reports[i].evaluations, 1u + 16u * i);  // start point, then 16 neighbours
        EXPECT_EQ(reports[i].best_cost, optimizer->history()[i].best_cost);
        EXPECT_GE(reports[i].evaluations_per_second, 0.0);
        if (i > 0) {
            EXPECT_GE(reports[i].elapsed_seconds, reports[i - 1].elapsed_seconds);
        }
    }
}

TEST(BatchRunner, TargetCostStopsAtTheFirstIterationReachingIt) {
    auto optimizer = make_optimizer("pso", box(5, -5.12, 5.12), 4);
    BatchRunner runner(2);
    Budget budget;
    budget.target_cost = 1.0;
    budget.max_iterations = 5000;  // safety net
    const RunResult result = runner.run(*optimizer, budget, rastrigin_factory());
    EXPECT_EQ(result.reason, StopReason::target_cost);
    EXPECT_LE(optimizer->best().cost, 1.0);
    const auto& history = optimizer->history();
    ASSERT_GE(history.size(), 2u);
    EXPECT_GT(history[history.size() - 2].best_cost, 1.0);
}

TEST(BatchRunner, StallStopsAfterThatManyIterationsWithoutImprovement) {
    class Flat : public CandidateEvaluator {
      public:
        double evaluate(const std::vector<double>&) override { return 2.5; }
    };
    auto optimizer = make_optimizer("ga", box(2, -1, 1), 1, {{"population", 8}});
    BatchRunner runner(2);
    Budget budget;
    budget.stall_iterations = 5;
    const RunResult result =
        runner.run(*optimizer, budget, [] { return std::make_unique<Flat>(); });
    EXPECT_EQ(result.reason, StopReason::stall);
    EXPECT_EQ(optimizer->iteration(), 6u);  // iteration 1 improves (from +inf), then 5 stalls
    EXPECT_EQ(optimizer->best().cost, 2.5);
}

TEST(BatchRunner, WallTimeBudget) {
    class Slow : public CandidateEvaluator {
      public:
        double evaluate(const std::vector<double>& x) override {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            return rastrigin(x);
        }
    };
    auto optimizer = make_optimizer("sa", box(2, -1, 1), 1, {{"neighbours", 4}});
    BatchRunner runner(2);
    Budget budget;
    budget.max_wall_seconds = 0.1;
    const RunResult result =
        runner.run(*optimizer, budget, [] { return std::make_unique<Slow>(); });
    EXPECT_EQ(result.reason, StopReason::max_wall_seconds);
    EXPECT_GE(result.wall_seconds, 0.1);
    EXPECT_LT(result.wall_seconds, 2.0);
    EXPECT_GT(optimizer->iteration(), 2u);
}

TEST(BatchRunner, CancelBetweenIterations) {
    auto optimizer = make_optimizer("pso", box(3, -5.12, 5.12), 6);
    BatchRunner runner(2);
    std::atomic<bool> cancel{false};
    const RunResult result = runner.run(
        *optimizer, Budget{}, rastrigin_factory(),
        [&](const RunProgress& p) {
            if (p.iteration == 3) {
                cancel = true;
            }
        },
        &cancel);
    EXPECT_EQ(result.reason, StopReason::cancelled);
    EXPECT_EQ(optimizer->iteration(), 3u);
    EXPECT_EQ(optimizer->evaluations(), 90u);

    // A flag that is already set stops before anything is evaluated.
    const RunResult again = runner.run(*optimizer, Budget{}, rastrigin_factory(), nullptr, &cancel);
    EXPECT_EQ(again.reason, StopReason::cancelled);
    EXPECT_EQ(again.evaluations, 0u);
}

TEST(BatchRunner, CancelMidBatchKeepsTheComputedCostsAndResumesExactly) {
    auto reference = make_optimizer("ga", box(4, -5.12, 5.12), 12);
    run_sequentially(*reference, 10);

    auto optimizer = make_optimizer("ga", box(4, -5.12, 5.12), 12);
    std::atomic<bool> cancel{false};
    std::atomic<int> calls{0};
    BatchRunner single(1);
    const RunResult cut = single.run(
        *optimizer, Budget{},
        [&] {
            return std::make_unique<HookedEvaluator>(&calls, [&](int call) {
                if (call == 50) {
                    cancel = true;  // during iteration 2 (after 40 + 10 evaluations)
                }
            });
        },
        nullptr, &cancel);
    EXPECT_EQ(cut.reason, StopReason::cancelled);
    EXPECT_EQ(optimizer->iteration(), 1u);
    EXPECT_EQ(optimizer->evaluations(), 50u);  // one thread: exactly the 10 computed are kept
    EXPECT_EQ(optimizer->ask().size(), 28u);   // 38 children minus the 10 told

    BatchRunner runner(4);
    Budget budget;
    budget.max_iterations = 10;
    runner.run(*optimizer, budget, rastrigin_factory());
    EXPECT_EQ(optimizer->serialize(), reference->serialize());
}

TEST(BatchRunner, EvaluatorExceptionPropagatesAfterTellingTheComputedCosts) {
    auto optimizer = make_optimizer("pso", box(3, -1, 1), 2);
    std::atomic<int> calls{0};
    BatchRunner runner(1);
    EXPECT_THROW(runner.run(*optimizer, Budget{},
                            [&] {
                                return std::make_unique<HookedEvaluator>(&calls, [](int call) {
                                    if (call == 5) {
                                        throw std::runtime_error("solver diverged");
                                    }
                                });
                            }),
                 std::runtime_error);
    EXPECT_EQ(optimizer->evaluations(), 4u);
    EXPECT_EQ(optimizer->ask().size(), 26u);

    BatchRunner pool(3);  // with several threads the pool survives and is reusable
    calls = 0;
    EXPECT_THROW(pool.run(*optimizer, Budget{},
                          [&] {
                              return std::make_unique<HookedEvaluator>(&calls, [](int call) {
                                  if (call == 3) {
                                      throw std::runtime_error("boom");
                                  }
                              });
                          }),
                 std::runtime_error);
    Budget budget;
    budget.max_iterations = 4;
    EXPECT_EQ(pool.run(*optimizer, budget, rastrigin_factory()).reason, StopReason::max_iterations);
}

TEST(BatchRunner, EvaluationTimeAccountingIsPlausible) {
    class Sleepy : public CandidateEvaluator {
      public:
        double evaluate(const std::vector<double>& x) override {
            std::this_thread::sleep_for(std::chrono::milliseconds(3));
            return rastrigin(x);
        }
    };
    auto optimizer = make_optimizer("sa", box(2, -1, 1), 1, {{"neighbours", 8}});
    BatchRunner runner(2);
    Budget budget;
    budget.max_iterations = 6;  // 1 + 5 * 8 = 41 evaluations
    const RunResult result =
        runner.run(*optimizer, budget, [] { return std::make_unique<Sleepy>(); });
    ASSERT_EQ(result.evaluations, 41u);
    // Each evaluation sleeps at least 3 ms; the summed time cannot exceed threads * wall time.
    EXPECT_GE(result.evaluation_seconds, 41 * 0.003);
    EXPECT_LE(result.evaluation_seconds, 2.0 * result.wall_seconds + 1e-6);
    // Two threads really share the sleeping: the 5 batches of 8 take about 4 sleeps each.
    EXPECT_LT(result.wall_seconds, result.evaluation_seconds);
}

TEST(BatchRunner, RejectsBadConfiguration) {
    EXPECT_THROW(BatchRunner(0), Error);
    BatchRunner runner(1);
    auto optimizer = make_optimizer("sa", box(2, -1, 1), 1);
    Budget budget;
    budget.max_wall_seconds = -1.0;
    EXPECT_THROW(runner.run(*optimizer, budget, rastrigin_factory()), Error);
    EXPECT_THROW(runner.run(*optimizer, Budget{}, EvaluatorFactory()), Error);
}

}  // namespace
}  // namespace trajswarm
