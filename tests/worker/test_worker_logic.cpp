// The worker's transport-free parts: problem cache entries, batch triage, the evaluation pool.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include <time.h>

#include "trajswarm/core/error.hpp"
#include "worker_test_support.hpp"
#include "workers/batch_triage.hpp"
#include "workers/cached_problem.hpp"
#include "workers/evaluation_pool.hpp"

namespace trajswarm::worker {
namespace {

using test::ReferenceProblem;

const ReferenceProblem& two_obstacles() {
    static const ReferenceProblem reference(std::string(TRAJSWARM_DEPLOY_DIR) +
                                            "/scenarios/two_obstacles.yaml");
    return reference;
}

trajswarm_idl::CandidateBatch valid_batch(std::size_t candidates, std::uint64_t batch_id,
                                          std::uint64_t seed) {
    Random random(seed);
    return test::make_batch(
        "req", 4, batch_id, "",
        test::random_candidates(two_obstacles().model, random, candidates, true), 100 * batch_id);
}

TEST(CachedProblem, BuildsTheModelAndOneWorkspacePerThread) {
    const auto problem = test::make_problem("req", 4, two_obstacles());
    const auto cached = build_cached_problem(problem, 3);
    ASSERT_TRUE(cached->ok()) << cached->error;
    EXPECT_EQ(cached->request_id, "req");
    EXPECT_EQ(cached->revision, 4u);
    EXPECT_EQ(cached->model->dimension(), 33);
    EXPECT_EQ(cached->workspaces.size(), 3u);
    EXPECT_TRUE(cached->error.empty());
}

TEST(CachedProblem, ReportsBadSourcesInsteadOfThrowing) {
    auto problem = test::make_problem("req", 1, two_obstacles());
    problem.scenario_yaml("name: broken\nnot_a_key: [1, 2\n");
    const auto bad_yaml = build_cached_problem(problem, 2);
    EXPECT_FALSE(bad_yaml->ok());
    EXPECT_FALSE(bad_yaml->error.empty());
    EXPECT_TRUE(bad_yaml->workspaces.empty());

    problem = test::make_problem("req", 1, two_obstacles());
    problem.robot_urdf("<robot name='r'><link name='base_link'/></robot>");
    const auto bad_robot = build_cached_problem(problem, 2);
    EXPECT_FALSE(bad_robot->ok());
    EXPECT_FALSE(bad_robot->error.empty());

    problem = test::make_problem("req", 1, two_obstacles());
    problem.dimension(32);
    const auto bad_dimension = build_cached_problem(problem, 2);
    EXPECT_FALSE(bad_dimension->ok());
    EXPECT_NE(bad_dimension->error.find("dimension is 32"), std::string::npos)
        << bad_dimension->error;
    EXPECT_NE(bad_dimension->error.find("33"), std::string::npos) << bad_dimension->error;
}

TEST(BatchTriage, AppliesTheProtocolRulesInOrder) {
    const auto cached = build_cached_problem(test::make_problem("req", 4, two_obstacles()), 1);
    ASSERT_TRUE(cached->ok());
    auto batch = valid_batch(3, 1, 7);

    EXPECT_EQ(triage_batch(batch, "me", cached.get()).action, BatchAction::kEvaluate);
    batch.assigned_worker("me");
    EXPECT_EQ(triage_batch(batch, "me", cached.get()).action, BatchAction::kEvaluate);
    batch.assigned_worker("someone-else");
    EXPECT_EQ(triage_batch(batch, "me", cached.get()).action, BatchAction::kNotAssigned);
    // Not ours is decided first, even without a problem.
    EXPECT_EQ(triage_batch(batch, "me", nullptr).action, BatchAction::kNotAssigned);
    batch.assigned_worker("");

    EXPECT_EQ(triage_batch(batch, "me", nullptr).action, BatchAction::kWaitForProblem);
    batch.problem_revision(5);
    EXPECT_EQ(triage_batch(batch, "me", cached.get()).action, BatchAction::kWaitForProblem);
    batch.problem_revision(3);
    EXPECT_EQ(triage_batch(batch, "me", cached.get()).action, BatchAction::kStale);
    batch.problem_revision(4);

    auto failed_problem = test::make_problem("req", 4, two_obstacles());
    failed_problem.dimension(1);
    const auto failed = build_cached_problem(failed_problem, 1);
    const auto decision = triage_batch(batch, "me", failed.get());
    EXPECT_EQ(decision.action, BatchAction::kProblemFailed);
    EXPECT_NE(decision.reason.find(failed->error), std::string::npos);
}

TEST(BatchTriage, RejectsMalformedBatches) {
    const auto cached = build_cached_problem(test::make_problem("req", 4, two_obstacles()), 1);
    ASSERT_TRUE(cached->ok());
    const auto good = valid_batch(3, 1, 8);
    EXPECT_TRUE(check_batch_shape(good, *cached->model).empty());

    auto short_values = good;
    short_values.values().pop_back();
    EXPECT_EQ(triage_batch(short_values, "me", cached.get()).action, BatchAction::kMalformed);

    auto extra_candidate = good;
    extra_candidate.candidate_ids().push_back(12345);
    EXPECT_EQ(triage_batch(extra_candidate, "me", cached.get()).action, BatchAction::kMalformed);

    // Consistent sizes but not the problem's dimension.
    auto wrong_dimension = good;
    wrong_dimension.dimension(11);
    wrong_dimension.values().resize(3 * 11);
    const auto d = triage_batch(wrong_dimension, "me", cached.get());
    EXPECT_EQ(d.action, BatchAction::kMalformed);
    EXPECT_NE(d.reason.find("dimension 11"), std::string::npos) << d.reason;

    auto zero_dimension = good;
    zero_dimension.dimension(0);
    EXPECT_EQ(triage_batch(zero_dimension, "me", cached.get()).action, BatchAction::kMalformed);

    for (double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()}) {
        auto non_finite = good;
        non_finite.values()[40] = bad;  // candidate 1, value 7
        const auto n = triage_batch(non_finite, "me", cached.get());
        EXPECT_EQ(n.action, BatchAction::kMalformed);
        EXPECT_NE(n.reason.find("value 7 of candidate " + std::to_string(good.candidate_ids()[1])),
                  std::string::npos)
            << n.reason;
    }

    // Bounds: exactly on them is fine, beyond the tolerance is not (a weight <= 0 would make
    // evaluate() throw).
    const auto& lower = cached->model->path().lower_bounds();
    const auto& upper = cached->model->path().upper_bounds();
    auto on_bounds = good;
    for (std::size_t i = 0; i < 33; ++i) {
        on_bounds.values()[i] = lower[static_cast<Eigen::Index>(i)];
        on_bounds.values()[33 + i] = upper[static_cast<Eigen::Index>(i)];
    }
    EXPECT_TRUE(check_batch_shape(on_bounds, *cached->model).empty());
    auto below = good;
    below.values()[33 + 30] = lower[30] - 1e-6 * (upper[30] - lower[30]);  // a weight
    const auto b = triage_batch(below, "me", cached.get());
    EXPECT_EQ(b.action, BatchAction::kMalformed);
    EXPECT_NE(b.reason.find("value 30 of candidate " + std::to_string(good.candidate_ids()[1]) +
                            " (" + std::to_string(below.values()[63]) + ") is outside"),
              std::string::npos)
        << b.reason;
    auto above = good;
    above.values()[2] = upper[2] + 1e-3;
    EXPECT_EQ(triage_batch(above, "me", cached.get()).action, BatchAction::kMalformed);

    // An empty batch is well formed (answered with empty sequences).
    auto empty = good;
    empty.candidate_ids().clear();
    empty.values().clear();
    EXPECT_EQ(triage_batch(empty, "me", cached.get()).action, BatchAction::kEvaluate);
}

// Collects completions from the pool's threads.
struct Completions {
    void add(trajswarm_idl::EvaluationBatch&& batch) {
        std::lock_guard<std::mutex> lock(mutex);
        batches.push_back(std::move(batch));
        changed.notify_all();
    }
    bool wait_for(std::size_t count) {
        std::unique_lock<std::mutex> lock(mutex);
        return changed.wait_for(lock, std::chrono::seconds(20),
                                [&] { return batches.size() >= count; });
    }
    std::mutex mutex;
    std::condition_variable changed;
    std::vector<trajswarm_idl::EvaluationBatch> batches;
};

TEST(EvaluationPool, ResultsAreBitIdenticalToInProcessEvaluation) {
    constexpr std::size_t kThreads = 3;
    const auto cached =
        build_cached_problem(test::make_problem("req", 4, two_obstacles()), kThreads);
    ASSERT_TRUE(cached->ok());
    Completions completions;
    EvaluationPool pool(kThreads, "pool-test",
                        [&](trajswarm_idl::EvaluationBatch&& b) { completions.add(std::move(b)); });
    EXPECT_EQ(pool.threads(), kThreads);

    const std::vector<std::size_t> sizes = {1, 7, 2, 0, 16, 5};
    std::vector<trajswarm_idl::CandidateBatch> sent;
    std::uint64_t total = 0;
    for (std::size_t b = 0; b < sizes.size(); ++b) {
        sent.push_back(valid_batch(sizes[b], b + 1, 1000 + b));
        total += sizes[b];
        pool.submit(cached, sent.back());
    }
    ASSERT_TRUE(completions.wait_for(sizes.size()));
    ASSERT_TRUE(pool.wait_until_idle(std::chrono::seconds(5)));
    EXPECT_EQ(pool.outstanding(), 0u);
    EXPECT_EQ(pool.counters().evaluations, total);
    EXPECT_GT(pool.counters().busy_seconds, 0.0);

    for (const auto& batch : sent) {
        const trajswarm_idl::EvaluationBatch* got = nullptr;
        for (const auto& c : completions.batches)
            if (c.batch_id() == batch.batch_id())
                got = &c;
        ASSERT_NE(got, nullptr) << "batch " << batch.batch_id() << " not completed";
        if (batch.candidate_ids().empty()) {
            EXPECT_TRUE(got->costs().empty());
            EXPECT_EQ(got->worker_id(), "pool-test");
            continue;
        }
        const auto differences = test::check_evaluation(*got, batch, *cached->model, "pool-test");
        EXPECT_TRUE(differences.empty())
            << "batch " << batch.batch_id() << ": " << differences.front();
    }

    // The comparison itself sees a one-ulp change and a reordering.
    const auto completed = [&](std::uint64_t batch_id) {
        return *std::find_if(completions.batches.begin(), completions.batches.end(),
                             [&](const auto& b) { return b.batch_id() == batch_id; });
    };
    auto changed = completed(2);
    const auto& original = sent[1];
    ASSERT_EQ(changed.costs().size(), 7u);
    auto& last = changed.costs().back();
    last.min_clearance(std::nextafter(last.min_clearance(), 1e300));
    const auto ulp = test::check_evaluation(changed, original, *cached->model, "pool-test");
    ASSERT_EQ(ulp.size(), 1u);
    EXPECT_EQ(ulp[0], "min_clearance[" + std::to_string(changed.costs().size() - 1) + "]");
    auto reordered = sent[4];
    std::swap(reordered.candidate_ids()[0], reordered.candidate_ids()[1]);
    EXPECT_FALSE(
        test::check_evaluation(completed(5), reordered, *cached->model, "pool-test").empty());
}

TEST(EvaluationPool, DiscardsOnlyBatchesThatHaveNotStarted) {
    const auto cached = build_cached_problem(test::make_problem("req", 4, two_obstacles()), 1);
    ASSERT_TRUE(cached->ok());
    Completions completions;
    EvaluationPool pool(1, "pool-test",
                        [&](trajswarm_idl::EvaluationBatch&& b) { completions.add(std::move(b)); });
    // The single thread starts on the first batch (1000 candidates, ~70 ms or more) at once.
    pool.submit(cached, valid_batch(1000, 1, 1));
    for (std::uint64_t b = 2; b <= 5; ++b)
        pool.submit(cached, valid_batch(50, b, b));
    while (pool.counters().evaluations == 0)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    EXPECT_EQ(pool.discard_unstarted(), 4u);
    ASSERT_TRUE(pool.wait_until_idle(std::chrono::seconds(20)));
    ASSERT_EQ(completions.batches.size(), 1u);
    EXPECT_EQ(completions.batches[0].batch_id(), 1u);
    EXPECT_EQ(completions.batches[0].costs().size(), 1000u);
    EXPECT_EQ(pool.counters().evaluations, 1000u);
}

TEST(EvaluationPool, RejectsAnIdleSpinOutOfRange) {
    const auto none = [](trajswarm_idl::EvaluationBatch&&) {};
    EXPECT_THROW(EvaluationPool(1, "pool-test", none, std::chrono::microseconds(-1)), Error);
    EXPECT_THROW(EvaluationPool(1, "pool-test", none,
                                EvaluationPool::kMaxIdleSpin + std::chrono::microseconds(1)),
                 Error);
    EXPECT_NO_THROW(EvaluationPool(1, "pool-test", none, EvaluationPool::kMaxIdleSpin));
}

// Behaviour, not time: the pool's idle counters say whether a thread slept, spun, or took a
// batch while spinning, so the test holds on a loaded machine (it used to assert CPU seconds,
// and failed when another process took the core: 0.00015 s against > 0.005 s).
template <typename Predicate>
bool eventually(Predicate predicate) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!predicate()) {
        if (std::chrono::steady_clock::now() > until)
            return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return true;
}

TEST(EvaluationPool, IdleSpinTakesTheNextBatchThenSleeps) {
    const auto cached = build_cached_problem(test::make_problem("req", 4, two_obstacles()), 1);
    ASSERT_TRUE(cached->ok());
    Completions completions;
    {
        EvaluationPool pool(
            1, "pool-test",
            [&](trajswarm_idl::EvaluationBatch&& b) { completions.add(std::move(b)); },
            EvaluationPool::kMaxIdleSpin);
        // An idle pool that has not evaluated anything sleeps, and never spins.
        ASSERT_TRUE(eventually([&] { return pool.idle_counters().sleeps == 1; }));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        EXPECT_EQ(pool.idle_counters().spins, 0u);
        EXPECT_EQ(pool.idle_counters().polls, 0u);

        // After a batch the thread spins (polls) instead of sleeping...
        pool.submit(cached, valid_batch(3, 1, 1));
        ASSERT_TRUE(completions.wait_for(1));
        ASSERT_TRUE(eventually([&] { return pool.idle_counters().spins == 1; }));
        const auto before_second = pool.idle_counters();
        EXPECT_EQ(before_second.sleeps, 1u);
        // ...and a batch submitted then is taken without waking a sleeping thread (the spin
        // lasts up to 1 s, far more than this takes even on a loaded machine).
        const auto second = valid_batch(4, 2, 2);
        pool.submit(cached, second);
        ASSERT_TRUE(completions.wait_for(2));
        const auto after_second = pool.idle_counters();
        EXPECT_EQ(after_second.sleeps, 1u) << "the second batch needed a wake-up";
        EXPECT_EQ(after_second.spins_that_found_work, 1u);
        EXPECT_TRUE(
            test::check_evaluation(completions.batches[1], second, *cached->model, "pool-test")
                .empty());

        // When its spin runs out with nothing queued it sleeps, and a sleeping thread polls no
        // more.
        ASSERT_TRUE(eventually([&] { return pool.idle_counters().sleeps == 2; }));
        const auto asleep = pool.idle_counters();
        EXPECT_EQ(asleep.spins, 2u);
        EXPECT_EQ(asleep.spins_that_found_work, 1u);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        EXPECT_EQ(pool.idle_counters().polls, asleep.polls);

        // Stopping interrupts a spin (the destructor would otherwise wait for it).
        pool.submit(cached, valid_batch(1, 3, 3));
        ASSERT_TRUE(completions.wait_for(3));
    }
    EXPECT_EQ(completions.batches.size(), 3u);
}

}  // namespace
}  // namespace trajswarm::worker
