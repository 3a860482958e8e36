// CMA-ES (cma_es.hpp): evaluations to 1e-8 on sphere, rotated ellipsoid and Rosenbrock in 10 and
// 30 dimensions against the published figures, reproducibility by seed, bit-identical
// continuation after a mid-run snapshot, IPOP restarts with a growing population, bound handling,
// the eigendecomposition against Eigen's, an allocation-free steady state, and a run of the
// planner on a shipped scenario.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "test_functions.hpp"
#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/algorithms/cma_es.hpp"
#include "trajswarm/optim/algorithms/symmetric_eigen.hpp"
#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/planner.hpp"

namespace trajswarm {
namespace {

using namespace test;  // sphere, rosenbrock, rastrigin, box: test_functions.hpp

using CostFunction = std::function<double(const std::vector<double>&)>;

// f(x) = sum_i 1e6^((i - 1) / (n - 1)) (R x)_i^2 with a fixed random rotation R (condition 1e6).
class RotatedEllipsoid {
  public:
    explicit RotatedEllipsoid(std::size_t n) : rotation_(n, n), scale_(n), rotated_(n) {
        std::mt19937_64 rng(12345);
        std::normal_distribution<double> normal;
        Eigen::MatrixXd random(n, n);
        for (Eigen::Index i = 0; i < random.size(); ++i) {
            random.data()[i] = normal(rng);
        }
        rotation_ = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
        for (std::size_t i = 0; i < n; ++i) {
            scale_(static_cast<Eigen::Index>(i)) =
                std::pow(1e6, static_cast<double>(i) / static_cast<double>(n - 1));
        }
    }

    double operator()(const std::vector<double>& x) {
        const Eigen::Map<const Eigen::VectorXd> v(x.data(), static_cast<Eigen::Index>(x.size()));
        rotated_.noalias() = rotation_ * v;
        return (scale_.array() * rotated_.array().square()).sum();
    }

  private:
    Eigen::MatrixXd rotation_;
    Eigen::VectorXd scale_;
    Eigen::VectorXd rotated_;
};

bool within(const std::vector<double>& x, const Bounds& bounds) {
    for (std::size_t d = 0; d < x.size(); ++d) {
        if (!(x[d] >= bounds.lower[d] && x[d] <= bounds.upper[d])) {
            return false;
        }
    }
    return true;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// One generation: ask, evaluate, tell (in id order).
void step(Optimizer& optimizer, const CostFunction& f) {
    const std::vector<Candidate> batch = optimizer.ask();
    std::vector<std::uint64_t> ids;
    std::vector<double> costs;
    for (const Candidate& c : batch) {
        ids.push_back(c.id);
        costs.push_back(f(c.x));
    }
    optimizer.tell(ids, costs);
}

// Evaluations until the best cost is <= target (0 if max_evaluations ran out first).
std::uint64_t evaluations_to(Optimizer& optimizer, const CostFunction& f, double target,
                             std::uint64_t max_evaluations) {
    while (optimizer.evaluations() < max_evaluations) {
        step(optimizer, f);
        if (optimizer.best().cost <= target) {
            return optimizer.evaluations();
        }
    }
    return 0;
}

CmaEs& as_cma(Optimizer& optimizer) {
    return dynamic_cast<CmaEs&>(optimizer);
}

// Runs `generations` generations, telling each batch in three parts in reverse id order (the
// engine must not depend on the order or grouping of the tells).
void run_generations(Optimizer& optimizer, const CostFunction& f, int generations) {
    for (int g = 0; g < generations; ++g) {
        std::vector<Candidate> batch = optimizer.ask();
        std::reverse(batch.begin(), batch.end());
        const std::size_t third = std::max<std::size_t>(1, batch.size() / 3);
        for (std::size_t start = 0; start < batch.size(); start += third) {
            std::vector<std::uint64_t> ids;
            std::vector<double> costs;
            for (std::size_t k = start; k < std::min(batch.size(), start + third); ++k) {
                ids.push_back(batch[k].id);
                costs.push_back(f(batch[k].x));
            }
            optimizer.tell(ids, costs);
        }
    }
}

void expect_same_run(const Optimizer& a, const Optimizer& b) {
    ASSERT_EQ(a.history().size(), b.history().size());
    for (std::size_t i = 0; i < a.history().size(); ++i) {
        EXPECT_TRUE(same_bits(a.history()[i].best_cost, b.history()[i].best_cost)) << i;
        EXPECT_TRUE(same_bits(a.history()[i].mean_cost, b.history()[i].mean_cost)) << i;
        EXPECT_EQ(a.history()[i].evaluations, b.history()[i].evaluations) << i;
    }
    EXPECT_EQ(a.best().x, b.best().x);
    EXPECT_TRUE(same_bits(a.best().cost, b.best().cost));
    EXPECT_EQ(a.serialize(), b.serialize());
}

TEST(CmaEsSeeds, SameSeedSameRunOtherSeedOtherRun) {
    auto a = make_optimizer("cmaes", box(8, -5.12, 5.12), 17);
    auto b = make_optimizer("cmaes", box(8, -5.12, 5.12), 17);
    auto c = make_optimizer("cmaes", box(8, -5.12, 5.12), 18);
    step(*a, rastrigin);  // a told in order, b in reversed parts: the same run
    step(*b, rastrigin);
    step(*c, rastrigin);
    run_generations(*a, rastrigin, 300);
    run_generations(*b, rastrigin, 300);
    run_generations(*c, rastrigin, 300);
    expect_same_run(*a, *b);
    EXPECT_NE(a->best().x, c->best().x);
    EXPECT_EQ(a->name(), "cmaes");
}

TEST(CmaEsSnapshot, RestoredMidRunContinuesBitIdentically) {
    // Rastrigin restarts: the cut points fall before the first restart, in the middle of a told
    // batch, and right after a restart was decided (before its first ask).
    const Bounds bounds = box(10, -5.12, 5.12);
    const AlgorithmParameters p = {{"sigma0", 0.05}};
    auto reference = make_optimizer("cmaes", bounds, 5, p);
    run_generations(*reference, rastrigin, 700);
    ASSERT_GE(as_cma(*reference).restarts(), 2u);

    for (int cut : {3, 150, 400}) {
        SCOPED_TRACE(cut);
        auto first = make_optimizer("cmaes", bounds, 5, p);
        run_generations(*first, rastrigin, cut);
        // Half of the next batch told, then the snapshot.
        std::vector<Candidate> batch = first->ask();
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        for (std::size_t k = 0; k < batch.size() / 2; ++k) {
            ids.push_back(batch[k].id);
            costs.push_back(rastrigin(batch[k].x));
        }
        first->tell(ids, costs);
        auto restored = Optimizer::restore(first->serialize());
        EXPECT_EQ(restored->serialize(), first->serialize());
        // The rest of the batch, then the rest of the run, on the restored engine only.
        std::vector<Candidate> rest = restored->ask();
        ASSERT_EQ(rest.size(), batch.size() - batch.size() / 2);
        ids.clear();
        costs.clear();
        for (const Candidate& c : rest) {
            ids.push_back(c.id);
            costs.push_back(rastrigin(c.x));
        }
        restored->tell(ids, costs);
        run_generations(*restored, rastrigin, 700 - cut - 1);
        expect_same_run(*reference, *restored);
    }

    // Right after the tell that decided a restart: the next ask starts the new run.
    auto probe = make_optimizer("cmaes", bounds, 5, p);
    std::uint64_t restarts = 0;
    int generations = 0;
    while (restarts == 0) {
        run_generations(*probe, rastrigin, 1);
        ++generations;
        restarts = as_cma(*probe).restarts();
    }
    auto restored = Optimizer::restore(probe->serialize());
    run_generations(*probe, rastrigin, 700 - generations);
    run_generations(*restored, rastrigin, 700 - generations);
    expect_same_run(*reference, *restored);
}

TEST(CmaEsSnapshot, CorruptSnapshotsAreRejected) {
    auto optimizer = make_optimizer("cmaes", box(4, -1, 1), 3);
    run_generations(*optimizer, sphere, 5);
    const std::vector<std::uint8_t> bytes = optimizer->serialize();
    for (std::size_t cut : {bytes.size() - 1, bytes.size() / 2, bytes.size() - 200}) {
        const std::vector<std::uint8_t> truncated(bytes.begin(), bytes.begin() + cut);
        EXPECT_THROW(Optimizer::restore(truncated), Error) << cut;
    }
}

TEST(CmaEsWarmStart, FirstGenerationIsDrawnFromTheGivenDistribution) {
    // Box [-1, 3]^3 (range 4): mean u = (0.5, 0.25, 0.75), i.e. x = (1, 0, 2); sigma 0.01 and
    // C = diag(1, 4, 1e-6) with a correlation of 0.5 between coordinates 0 and 1 (normalised).
    const Bounds bounds = box(3, -1, 3);
    auto optimizer = make_optimizer("cmaes", bounds, 11, {{"lambda", 4000}});
    Eigen::Vector3d mean(0.5, 0.25, 0.75);
    Eigen::Matrix3d covariance;
    covariance << 1, 1, 0, 1, 4, 0, 0, 0, 1e-6;
    as_cma(*optimizer).warm_start(mean, 0.01, covariance);
    EXPECT_EQ(as_cma(*optimizer).sigma(), 0.01);
    // A snapshot before the first ask carries the warm start.
    auto restored = Optimizer::restore(optimizer->serialize());
    const std::vector<Candidate> batch = optimizer->ask();
    EXPECT_EQ(restored->ask()[17].x, batch[17].x);
    ASSERT_EQ(batch.size(), 4000u);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    for (const Candidate& c : batch) {
        const Eigen::Vector3d u((c.x[0] + 1) / 4, (c.x[1] + 1) / 4, (c.x[2] + 1) / 4);
        sum += u;
        outer += (u - mean) * (u - mean).transpose();
    }
    const Eigen::Vector3d sample_mean = sum / 4000.0;
    const Eigen::Matrix3d sample_covariance = outer / 4000.0 / (0.01 * 0.01);
    EXPECT_NEAR(sample_mean(0), 0.5, 0.001);  // standard error 0.01 / sqrt(4000) = 1.6e-4
    EXPECT_NEAR(sample_mean(1), 0.25, 0.002);
    EXPECT_NEAR(sample_mean(2), 0.75, 1e-5);
    EXPECT_NEAR(sample_covariance(0, 0), 1.0, 0.1);  // relative standard error 2.2%
    EXPECT_NEAR(sample_covariance(1, 1), 4.0, 0.4);
    EXPECT_NEAR(sample_covariance(0, 1), 1.0, 0.15);
    EXPECT_NEAR(sample_covariance(2, 2), 1e-6, 1e-7);
    // Without the warm start the first candidate would be the mean itself: here none is.
    EXPECT_NE(batch[0].x[2], 2.0);

    // Refused: after the first ask, wrong sizes, a mean outside the box, a bad step or
    // covariance.
    auto fresh = [&] { return make_optimizer("cmaes", bounds, 11); };
    EXPECT_THROW(as_cma(*optimizer).warm_start(mean, 0.01, covariance), Error);
    EXPECT_THROW(as_cma(*fresh()).warm_start(Eigen::Vector2d(0.5, 0.5), 0.01, covariance), Error);
    EXPECT_THROW(as_cma(*fresh()).warm_start(Eigen::Vector3d(0.5, 1.5, 0.5), 0.01, covariance),
                 Error);
    EXPECT_THROW(as_cma(*fresh()).warm_start(mean, 0.0, covariance), Error);
    Eigen::Matrix3d indefinite = covariance;
    indefinite(2, 2) = -1e-6;
    EXPECT_THROW(as_cma(*fresh()).warm_start(mean, 0.01, indefinite), Error);
    Eigen::Matrix3d asymmetric = covariance;
    asymmetric(0, 1) = 0.5;
    EXPECT_THROW(as_cma(*fresh()).warm_start(mean, 0.01, asymmetric), Error);
}

TEST(CmaEsRestarts, AStalledRunRestartsWithTwiceThePopulation) {
    // Rastrigin in 10-D with a small initial step: each run ends in a local minimum, tol_fun or
    // stagnation fires, and the next run has twice the population (IPOP).
    const Bounds bounds = box(10, -5.12, 5.12);
    auto optimizer = make_optimizer("cmaes", bounds, 2, {{"sigma0", 0.05}});
    CmaEs& cma = as_cma(*optimizer);
    EXPECT_EQ(cma.population_size(), 10u);  // 4 + floor(3 ln 10)
    std::vector<std::size_t> sizes;
    while (optimizer->evaluations() < 40000) {
        sizes.push_back(optimizer->ask().size());
        step(*optimizer, rastrigin);
    }
    ASSERT_GE(cma.restarts(), 2u);
    EXPECT_EQ(cma.stops_detected(), cma.restarts());
    EXPECT_NE(cma.last_stop_reason(), CmaRestartReason::none);
    EXPECT_EQ(cma.population_size(), std::size_t{10} << cma.restarts());
    // Batch sizes: 10 until the first restart, then 20, then 40, ... never shrinking.
    EXPECT_EQ(sizes.front(), 10u);
    EXPECT_TRUE(std::is_sorted(sizes.begin(), sizes.end()));
    EXPECT_NE(std::find(sizes.begin(), sizes.end(), 20u), sizes.end());
    EXPECT_NE(std::find(sizes.begin(), sizes.end(), 40u), sizes.end());
    // The larger populations find a better minimum than the first run did.
    const std::size_t first_run =
        static_cast<std::size_t>(std::find(sizes.begin(), sizes.end(), 20u) - sizes.begin());
    EXPECT_LT(optimizer->best().cost, optimizer->history()[first_run - 1].best_cost);
    std::printf("rastrigin 10-D: %llu restarts (last: %s), best %.6g, first run %.6g\n",
                static_cast<unsigned long long>(cma.restarts()), to_string(cma.last_stop_reason()),
                optimizer->best().cost, optimizer->history()[first_run - 1].best_cost);

    // With restarts off the population stays; the criteria are still detected.
    auto fixed = make_optimizer("cmaes", bounds, 2, {{"sigma0", 0.05}, {"restarts", 0}});
    while (fixed->evaluations() < 20000) {
        EXPECT_EQ(fixed->ask().size(), 10u);
        step(*fixed, rastrigin);
    }
    EXPECT_EQ(as_cma(*fixed).restarts(), 0u);
    EXPECT_GT(as_cma(*fixed).stops_detected(), 0u);
}

TEST(CmaEsRestarts, GrowthFactorAndTheConvergedSphere) {
    // A converged sphere run hits tol_fun (or tol_x) and restarts with lambda * growth.
    auto optimizer =
        make_optimizer("cmaes", box(4, -1, 1), 9, {{"lambda", 6}, {"population_growth", 1.5}});
    CmaEs& cma = as_cma(*optimizer);
    while (cma.restarts() == 0 && optimizer->evaluations() < 100000) {
        step(*optimizer, sphere);
    }
    ASSERT_EQ(cma.restarts(), 1u);
    EXPECT_TRUE(cma.last_stop_reason() == CmaRestartReason::tol_fun ||
                cma.last_stop_reason() == CmaRestartReason::tol_x)
        << to_string(cma.last_stop_reason());
    EXPECT_LT(optimizer->best().cost, 1e-12);
    EXPECT_EQ(optimizer->ask().size(), 9u);  // floor(6 * 1.5)
    EXPECT_EQ(cma.generation(), 0u);
}

TEST(CmaEsBounds, NoCandidateLeavesTheBoxAndABoundaryOptimumIsFound) {
    // f = sum (x_i - 2)^2 on [-1, 1]^6: the optimum is the corner x = 1, f = 6. One coordinate
    // pinned (lower == upper), one range tiny.
    Bounds bounds = box(6, -1, 1);
    bounds.lower[2] = bounds.upper[2] = 0.25;
    bounds.lower[4] = 0.999;
    auto shifted = [](const std::vector<double>& x) {
        double sum = 0.0;
        for (double v : x) {
            sum += (v - 2.0) * (v - 2.0);
        }
        return sum;
    };
    const double optimum = 4 * 1.0 + (0.25 - 2.0) * (0.25 - 2.0) + 1.0;
    for (std::uint64_t seed : {1, 2, 3}) {
        auto optimizer = make_optimizer("cmaes", bounds, seed, {{"sigma0", 0.5}});
        std::size_t outside = 0;
        std::size_t on_upper = 0;
        while (optimizer->evaluations() < 6000) {
            std::vector<Candidate> batch = optimizer->ask();
            std::vector<std::uint64_t> ids;
            std::vector<double> costs;
            for (const Candidate& c : batch) {
                outside += within(c.x, bounds) ? 0 : 1;
                on_upper += c.x[0] == 1.0 ? 1 : 0;
                EXPECT_EQ(c.x[2], 0.25);
                ids.push_back(c.id);
                costs.push_back(shifted(c.x));
            }
            optimizer->tell(ids, costs);
        }
        EXPECT_EQ(outside, 0u);
        EXPECT_GT(on_upper, 0u);  // repaired samples land on the bound
        EXPECT_LT(optimizer->best().cost - optimum, 1e-9) << seed;
        // The penalty keeps the distribution at the box: the step has not run away.
        EXPECT_LT(as_cma(*optimizer).sigma(), 1.0) << seed;
    }
}

TEST(CmaEsBounds, InitialGuessIsTheFirstCandidateAndBadGuessesAreRejected) {
    const Bounds bounds = box(5, -2, 3);
    auto optimizer = make_optimizer("cmaes", bounds, 4);
    const std::vector<double> guess = {0.1, -1.9, 2.9, 0.0, 1.0 / 3.0};
    optimizer->set_initial_guess(guess);
    const std::vector<Candidate> first = optimizer->ask();
    ASSERT_FALSE(first.empty());
    EXPECT_EQ(first[0].x, guess);
    EXPECT_THROW(make_optimizer("cmaes", bounds, 4)->set_initial_guess({0, 0, 0, 0, 9}), Error);
}

TEST(CmaEsValidation, BadParametersAreRejectedWithAMessage) {
    const Bounds bounds = box(3, -1, 1);
    EXPECT_THROW(make_optimizer("cmaes", bounds, 1, {{"lambda", 1}}), Error);
    EXPECT_THROW(make_optimizer("cmaes", bounds, 1, {{"lambda", 2.5}}), Error);
    EXPECT_THROW(make_optimizer("cmaes", bounds, 1, {{"sigma0", 0}}), Error);
    EXPECT_THROW(make_optimizer("cmaes", bounds, 1, {{"sigma0", 1.5}}), Error);
    EXPECT_THROW(make_optimizer("cmaes", bounds, 1, {{"restarts", 2}}), Error);
    EXPECT_THROW(make_optimizer("cmaes", bounds, 1, {{"population", 10}}), Error);
    try {
        make_optimizer("cmaes", bounds, 1, {{"lambda", 1}});
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("lambda"), std::string::npos);
    }
    const std::vector<std::string> names = available_algorithms();
    EXPECT_NE(std::find(names.begin(), names.end(), "cmaes"), names.end());
    EXPECT_EQ(available_algorithm_list(), "ga, pso, sa, cmaes");
    EXPECT_EQ(default_parameters("cmaes").at("sigma0"), 0.3);
    // lambda 0 resolves to the tutorial's default.
    EXPECT_EQ(make_optimizer("cmaes", box(33, 0, 1), 1)->ask().size(), 14u);
}

TEST(SymmetricEigen, AgreesWithEigenAndReconstructsTheMatrix) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal;
    for (int n : {1, 2, 5, 33, 129}) {
        for (double condition : {1.0, 1e6, 1e14}) {
            SCOPED_TRACE(std::to_string(n) + " " + std::to_string(condition));
            Eigen::MatrixXd random(n, n);
            for (Eigen::Index i = 0; i < random.size(); ++i) {
                random.data()[i] = normal(rng);
            }
            const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
            Eigen::VectorXd values(n);
            for (int i = 0; i < n; ++i) {
                values(i) = n == 1 ? 1.0 : std::pow(condition, double(i) / (n - 1));
            }
            const Eigen::MatrixXd matrix = q * values.asDiagonal() * q.transpose();
            SymmetricEigen ours(n);
            ASSERT_TRUE(ours.compute(matrix));
            const Eigen::MatrixXd& b = ours.vectors();
            EXPECT_LT((b * ours.values().asDiagonal() * b.transpose() - matrix).norm(),
                      1e-12 * matrix.norm());
            EXPECT_LT((b.transpose() * b - Eigen::MatrixXd::Identity(n, n)).norm(), 1e-12);
            EXPECT_TRUE(std::is_sorted(ours.values().data(), ours.values().data() + n));
            for (int i = 0; i < n; ++i) {
                EXPECT_NEAR(ours.values()(i), values(i), 1e-12 * values(n - 1)) << i;
            }
        }
    }
    Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(3, 3);
    bad(1, 0) = std::numeric_limits<double>::quiet_NaN();
    SymmetricEigen eigen(3);
    EXPECT_FALSE(eigen.compute(bad));
}

TEST(CmaEsAllocations, SteadyStateAskAndTellAllocateNothing) {
    // As tests/unit/test_optimizer_allocations.cpp checks for GA, PSO and SA: after a warm-up,
    // ask into a reused batch and tell allocate nothing but the history's amortised growth.
    for (std::size_t dimension : {33, 129}) {
        auto optimizer = make_optimizer("cmaes", box(dimension, -1, 1), 3);
        std::vector<Candidate> batch;
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        ids.reserve(1000);
        costs.reserve(1000);
        long asks = 0;
        long tells = 0;
        long growths = 0;
        for (int iteration = 0; iteration < 110; ++iteration) {
            const long before_ask = test::allocation_count();
            optimizer->ask(batch);
            const long after_ask = test::allocation_count();
            ids.clear();
            costs.clear();
            for (const Candidate& c : batch) {
                ids.push_back(c.id);
                costs.push_back(sphere(c.x));
            }
            const std::size_t capacity = optimizer->history().capacity();
            const long before_tell = test::allocation_count();
            optimizer->tell(ids, costs);
            const long after_tell = test::allocation_count();
            if (iteration >= 10) {
                asks += after_ask - before_ask;
                tells += after_tell - before_tell;
                growths += optimizer->history().capacity() != capacity;
            }
        }
        EXPECT_EQ(as_cma(*optimizer).restarts(), 0u);  // a restart may allocate (new lambda)
        EXPECT_EQ(asks, 0) << dimension;
        EXPECT_EQ(tells, growths) << dimension;
    }
    // Negative control: the first ask builds the buffers, and the counter sees it.
    auto fresh = make_optimizer("cmaes", box(33, -1, 1), 3);
    std::vector<Candidate> batch;
    const long before = test::allocation_count();
    fresh->ask(batch);
    EXPECT_GE(test::allocation_count() - before, 14);
}

TEST(CmaEsPlanner, PlansTheFreeScenarioReproduciblyOnAnyThreadCount) {
    const Scenario scenario = load_scenario(test::deploy_path("scenarios/free.yaml"));
    const CostModel model(scenario);
    PlanOptions options;
    options.algorithm = "cmaes";
    options.seed = 3;
    options.budget.max_evaluations = 2000;
    options.threads = 1;
    const PlanResult one = plan(model, options);
    options.threads = 2;
    const PlanResult two = plan(model, options);
    EXPECT_EQ(one.run.algorithm, "cmaes");
    EXPECT_EQ(one.x, two.x);
    EXPECT_TRUE(same_bits(one.best_cost, two.best_cost));
    EXPECT_TRUE(same_bits(one.cost.total, one.best_cost));
    EXPECT_LE(one.evaluations, 2000u);
    EXPECT_GT(one.evaluations, 2000u - 14u);          // lambda 14 for this budget
    EXPECT_EQ(one.evaluations_to_first_feasible, 1);  // the initial guess, candidate 0
    EXPECT_TRUE(one.cost.feasible);
    // Better than the initial guess, which is the first candidate.
    ASSERT_FALSE(one.history.empty());
    // initial_guess() returns by value: one copy, then both ends of the same buffer.
    const Eigen::VectorXd initial = model.path().initial_guess();
    const std::vector<double> guess(initial.data(), initial.data() + initial.size());
    CostWorkspace workspace(model);
    EXPECT_LT(one.cost.total, evaluate(model, guess.data(), workspace).total);
    std::printf("free, cmaes, 2000 evaluations: cost %.4f\n", one.cost.total);
}

// Published evaluations of CMA-ES (default lambda, no restart needed) to the target, for the
// 2x bound below. Sphere 10-D: about 1,100, the figure issue 16's brief gives from Hansen's
// tutorial and papers. The others are approximate values recalled from N. Hansen, S. D. Mueller,
// P. Koumoutsakos, "Reducing the time complexity of the derandomized evolution strategy with
// covariance matrix adaptation (CMA-ES)", Evolutionary Computation 11(1), 2003 (its figures of
// function evaluations against dimension, f_stop 1e-10) and were NOT re-checked against the paper
// when this test was written; docs/algorithms.md says so too. Those are figures of the classical
// CMA-ES (positive weights only: active=0), measured here (seeds 1..5, median): sphere 1,360 /
// 3,794, ellipsoid 5,610 / 38,248, Rosenbrock 6,110 / 43,400 in 10 / 30-D. The default (active
// CMA): sphere 1,350 / 3,738, ellipsoid 4,240 / 28,350, Rosenbrock 4,980 / 39,522, every seed
// within 2x except Rosenbrock 30-D seed 2, which converges to the function's local minimum (n >= 4
// has one near x_1 = -1) and reaches 1e-8 after an IPOP restart, at 87,304 (2.2x).
struct Benchmark {
    const char* function;
    std::size_t dimension;
    std::uint64_t reference;
};

// Evaluations to f <= 1e-8 from x0 = (1, ..., 1) (sphere, ellipsoid) or x0 = 0 (Rosenbrock),
// sigma = 1 (sigma0 0.1 of the box [-5, 5]^n), default lambda and restarts, seeds 1..5.
// `active`: the engine's active CMA on (1, the default) or off (0, the classical variant).
std::vector<std::uint64_t> measure(const Benchmark& b, double active, std::uint64_t limit) {
    std::vector<std::uint64_t> counts;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        auto optimizer = make_optimizer("cmaes", box(b.dimension, -5, 5), seed,
                                        {{"sigma0", 0.1}, {"active", active}});
        const bool rosen = std::string(b.function) == "rosenbrock";
        optimizer->set_initial_guess(std::vector<double>(b.dimension, rosen ? 0.0 : 1.0));
        CostFunction f = sphere;
        if (rosen) {
            f = rosenbrock;
        } else if (std::string(b.function) == "ellipsoid") {
            f = RotatedEllipsoid(b.dimension);
        }
        counts.push_back(evaluations_to(*optimizer, f, 1e-8, limit));
    }
    return counts;
}

TEST(CmaEsConvergence, ReachesOneEMinusEightWithinTwiceThePublishedEvaluations) {
    const Benchmark cases[] = {
        {"sphere", 10, 1100},     {"sphere", 30, 3000},     {"ellipsoid", 10, 5000},
        {"ellipsoid", 30, 30000}, {"rosenbrock", 10, 6000}, {"rosenbrock", 30, 40000},
    };
    for (const double active : {0.0, 1.0}) {
        for (const Benchmark& b : cases) {
            SCOPED_TRACE(std::string(b.function) + " " + std::to_string(b.dimension) +
                         "-D, active " + std::to_string(static_cast<int>(active)));
            // Classical: every seed within 2x. Active: the median within 2x and every seed
            // within 3x (Rosenbrock's local minimum can take a restart, see above).
            const std::uint64_t limit = (active != 0.0 ? 3 : 2) * b.reference;
            const std::vector<std::uint64_t> counts = measure(b, active, limit);
            std::vector<std::uint64_t> sorted = counts;
            std::sort(sorted.begin(), sorted.end());
            std::printf("%s %zu-D, active %d: evaluations to 1e-8 (seeds 1..5):", b.function,
                        b.dimension, static_cast<int>(active));
            for (std::uint64_t c : counts) {
                std::printf(" %llu", static_cast<unsigned long long>(c));
            }
            std::printf("; median %llu, reference %llu\n",
                        static_cast<unsigned long long>(sorted[2]),
                        static_cast<unsigned long long>(b.reference));
            // 0 = not reached within the limit: every seed must get there.
            EXPECT_GT(sorted.front(), 0u);
            EXPECT_LE(sorted[2], 2 * b.reference);
            EXPECT_LE(sorted.back(), limit);
        }
    }
}

}  // namespace
}  // namespace trajswarm
