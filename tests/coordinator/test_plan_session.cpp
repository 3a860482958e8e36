// PlanSession: the planner's rules around the optimiser, independent of who evaluates. References:
// the bare engine driven by BatchRunner, an uninterrupted session (for out-of-order, partial,
// duplicate and restored tells) and direct scans of the candidates handed out.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/planning/batch_runner.hpp"
#include "trajswarm/planning/plan_session.hpp"
#include "trajswarm/planning/planner.hpp"

using namespace trajswarm;

namespace {

constexpr std::size_t kDimension = 5;

// A synthetic cost: shifted sphere; "feasible" once it is close enough to the optimum.
CostBreakdown synthetic(const std::vector<double>& x) {
    CostBreakdown b;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double d = x[i] - 0.3 * static_cast<double>(i);
        b.total += d * d;
    }
    b.execution_time = x[0];
    b.feasible = b.total < 0.05;
    b.colliding_samples = b.feasible ? 0 : 3;
    return b;
}

class SyntheticEvaluator : public CandidateEvaluator {
  public:
    double evaluate(const std::vector<double>& x) override { return synthetic(x).total; }
};

PlanSessionSpec spec(const std::string& algorithm, std::uint64_t max_evaluations) {
    PlanSessionSpec s;
    s.algorithm = algorithm;
    s.seed = 42;
    s.budget.max_evaluations = max_evaluations;
    s.bounds.lower.assign(kDimension, -1.0);
    s.bounds.upper.assign(kDimension, 2.0);
    s.initial_guess.assign(kDimension, 0.0);
    return s;
}

std::vector<CostBreakdown> evaluate_all(const std::vector<Candidate>& candidates) {
    std::vector<CostBreakdown> out;
    for (const Candidate& c : candidates)
        out.push_back(synthetic(c.x));
    return out;
}

std::vector<std::uint64_t> ids_of(const std::vector<Candidate>& candidates) {
    std::vector<std::uint64_t> ids;
    for (const Candidate& c : candidates)
        ids.push_back(c.id);
    return ids;
}

// Runs a session to the end telling each iteration whole, in id order. Records every candidate.
void run_in_order(PlanSession& session, std::vector<Candidate>* seen = nullptr) {
    while (!session.stopped()) {
        const std::vector<Candidate> batch = session.pending();
        ASSERT_FALSE(batch.empty());
        if (seen)
            seen->insert(seen->end(), batch.begin(), batch.end());
        ASSERT_TRUE(session.tell(ids_of(batch), evaluate_all(batch), 0.0));
    }
}

void expect_same_run(const PlanSession& a, const PlanSession& b) {
    EXPECT_EQ(a.stop_reason(), b.stop_reason());
    EXPECT_EQ(a.iteration(), b.iteration());
    EXPECT_EQ(a.evaluations(), b.evaluations());
    EXPECT_EQ(a.optimizer().best().x, b.optimizer().best().x);
    EXPECT_EQ(a.optimizer().best().cost, b.optimizer().best().cost);
    EXPECT_EQ(a.evaluations_to_first_feasible(), b.evaluations_to_first_feasible());
    ASSERT_EQ(a.optimizer().history().size(), b.optimizer().history().size());
    for (std::size_t i = 0; i < a.optimizer().history().size(); ++i) {
        EXPECT_EQ(a.optimizer().history()[i].best_cost, b.optimizer().history()[i].best_cost);
        EXPECT_EQ(a.optimizer().history()[i].mean_cost, b.optimizer().history()[i].mean_cost);
    }
}

TEST(PlanSession, MatchesTheBareEngineOnABatchRunner) {
    for (const std::string algorithm : {"ga", "pso", "sa", "cmaes"}) {
        // 30 iterations' worth: no budget clipping, both stop on max_evaluations.
        PlanSessionSpec s = spec(algorithm, 0);
        s.budget.max_iterations = 30;
        PlanSession session(s);
        run_in_order(session);

        auto engine = make_optimizer(algorithm, s.bounds, s.seed,
                                     resolve_parameters(algorithm, {}, s.budget));
        engine->set_initial_guess(s.initial_guess);
        BatchRunner runner(2);
        runner.run(*engine, s.budget, [] { return std::make_unique<SyntheticEvaluator>(); });

        EXPECT_EQ(session.stop_reason(), StopReason::max_iterations) << algorithm;
        EXPECT_EQ(session.iteration(), 30u);
        EXPECT_EQ(session.evaluations(), engine->evaluations()) << algorithm;
        EXPECT_EQ(session.optimizer().best().x, engine->best().x) << algorithm;
        EXPECT_EQ(session.optimizer().best().cost, engine->best().cost) << algorithm;
        EXPECT_EQ(session.optimizer().history().back().mean_cost,
                  engine->history().back().mean_cost);
        // The reported breakdown is the best x's own.
        ASSERT_TRUE(session.has_best());
        const CostBreakdown expected = synthetic(engine->best().x);
        EXPECT_EQ(session.best_breakdown().total, expected.total);
        EXPECT_EQ(session.best_breakdown().execution_time, expected.execution_time);
        EXPECT_EQ(session.best_breakdown().feasible, expected.feasible);
    }
}

TEST(PlanSession, NeverExceedsTheEvaluationBudget) {
    // GA, population 40 and 2 elites: batches of 40, then 38. 1028 is exactly 27 batches; one
    // evaluation less must leave the last batch out (the engine's own rule would overshoot).
    for (std::uint64_t budget : {1027u, 1028u, 1065u, 1066u}) {
        PlanSession session(spec("ga", budget));
        run_in_order(session);
        const std::uint64_t generations = 1 + (budget - 40) / 38;
        EXPECT_EQ(session.stop_reason(), StopReason::max_evaluations);
        EXPECT_EQ(session.evaluations(), 40 + 38 * (generations - 1)) << budget;
        EXPECT_EQ(session.iteration(), generations);
        EXPECT_TRUE(session.pending().empty());
    }
    EXPECT_THROW(PlanSession(spec("ga", 39)), Error);  // smaller than the first batch
    PlanSessionSpec unlimited = spec("ga", 0);
    EXPECT_THROW(PlanSession{unlimited}, Error);  // no stop rule at all
    PlanSessionSpec nan_time = spec("ga", 100);
    nan_time.budget.max_wall_seconds = std::nan("");
    EXPECT_THROW(PlanSession{nan_time}, Error);
    PlanSessionSpec unknown = spec("nelder-mead", 100);
    EXPECT_THROW(PlanSession{unknown}, Error);
}

TEST(PlanSession, FirstFeasibleIsCountedInCandidateIdOrder) {
    PlanSessionSpec s = spec("ga", 2000);
    s.initial_guess.assign(kDimension, -1.0);  // infeasible start
    PlanSession session(s);
    std::vector<Candidate> seen;
    run_in_order(session, &seen);
    std::int64_t expected = -1;
    for (std::size_t i = 0; i < seen.size(); ++i) {
        EXPECT_EQ(seen[i].id, i);  // ids are consecutive from 0
        if (synthetic(seen[i].x).feasible) {
            expected = static_cast<std::int64_t>(i + 1);
            break;
        }
    }
    ASSERT_GT(expected, 40);  // not in the first batch: the count must cross batches
    EXPECT_EQ(session.evaluations_to_first_feasible(), expected);
}

TEST(PlanSession, ResultsInAnyOrderPartsAndDuplicatesGiveTheSameRun) {
    for (const std::string algorithm : {"ga", "pso", "sa", "cmaes"}) {
        PlanSession reference(spec(algorithm, 1500));
        run_in_order(reference);

        PlanSession shuffled(spec(algorithm, 1500));
        std::mt19937 rng(7);
        while (!shuffled.stopped()) {
            std::vector<Candidate> batch = shuffled.pending();
            std::shuffle(batch.begin(), batch.end(), rng);
            // Three parts; the second repeats part of the first with wrong costs (ignored).
            const std::size_t third = batch.size() / 3;
            std::vector<Candidate> a(batch.begin(), batch.begin() + third);
            std::vector<Candidate> b(batch.begin() + third, batch.begin() + 2 * third);
            std::vector<Candidate> c(batch.begin() + 2 * third, batch.end());
            EXPECT_FALSE(shuffled.tell(ids_of(a), evaluate_all(a), 0.0));
            std::vector<Candidate> b_dup = b;
            std::vector<CostBreakdown> b_results = evaluate_all(b);
            if (!a.empty()) {
                b_dup.push_back(a.front());
                CostBreakdown wrong;
                wrong.total = -1e9;
                b_results.push_back(wrong);
            }
            EXPECT_FALSE(shuffled.tell(ids_of(b_dup), b_results, 0.0));
            EXPECT_EQ(shuffled.pending().size(), c.size());
            EXPECT_TRUE(shuffled.tell(ids_of(c), evaluate_all(c), 0.0));
        }
        expect_same_run(reference, shuffled);
    }
}

TEST(PlanSession, RestoredSnapshotContinuesBitIdentically) {
    for (const std::string algorithm : {"ga", "pso", "sa", "cmaes"}) {
        PlanSessionSpec s = spec(algorithm, 1600);
        s.initial_guess.assign(kDimension, -1.0);
        PlanSession reference(s);
        run_in_order(reference);

        // Stop after a few iterations with half of the next one told, serialize, restore.
        PlanSession first(s);
        for (int i = 0; i < 4; ++i) {
            const auto batch = first.pending();
            first.tell(ids_of(batch), evaluate_all(batch), 0.5 * (i + 1));
        }
        std::vector<Candidate> half = first.pending();
        half.resize(half.size() / 2);
        first.tell(ids_of(half), evaluate_all(half), 2.5);
        const std::vector<std::uint8_t> bytes = first.serialize();
        // The coordinator writes its checkpoints into a reused buffer: same bytes.
        ByteWriter reused(std::vector<std::uint8_t>(3 * bytes.size(), 0xab));
        first.write_snapshot(reused);
        EXPECT_EQ(reused.bytes(), bytes);
        std::unique_ptr<PlanSession> restored = PlanSession::restore(bytes);
        EXPECT_EQ(restored->serialize(), bytes);
        EXPECT_EQ(restored->elapsed_seconds(), 2.5);
        EXPECT_EQ(restored->pending().size(), first.pending().size());
        EXPECT_EQ(restored->spec().budget.max_evaluations, 1600u);
        run_in_order(*restored);
        expect_same_run(reference, *restored);
        EXPECT_EQ(restored->best_breakdown().total, reference.best_breakdown().total);

        // A finished session round-trips too.
        auto finished = PlanSession::restore(reference.serialize());
        EXPECT_TRUE(finished->stopped());
        EXPECT_TRUE(finished->pending().empty());
        expect_same_run(reference, *finished);
    }
}

TEST(PlanSession, CorruptSnapshotsAreRejected) {
    PlanSession session(spec("ga", 400));
    const auto batch = session.pending();
    session.tell(ids_of(batch), evaluate_all(batch), 0.0);
    const std::vector<std::uint8_t> bytes = session.serialize();
    for (std::size_t cut : {std::size_t{0}, std::size_t{7}, bytes.size() / 2, bytes.size() - 1}) {
        EXPECT_THROW(PlanSession::restore({bytes.begin(), bytes.begin() + cut}), Error) << cut;
    }
    std::vector<std::uint8_t> wrong_magic = bytes;
    wrong_magic[0] ^= 0xff;
    EXPECT_THROW(PlanSession::restore(wrong_magic), Error);
    std::vector<std::uint8_t> trailing = bytes;
    trailing.push_back(0);
    EXPECT_THROW(PlanSession::restore(trailing), Error);
}

TEST(PlanSession, CancelAndWallTimeStopWithoutTellingThePartialIteration) {
    PlanSession session(spec("ga", 4000));
    auto batch = session.pending();
    session.tell(ids_of(batch), evaluate_all(batch), 0.0);
    batch = session.pending();
    batch.resize(10);
    session.tell(ids_of(batch), evaluate_all(batch), 0.0);
    session.cancel();
    EXPECT_EQ(session.stop_reason(), StopReason::cancelled);
    EXPECT_EQ(session.iteration(), 1u);
    EXPECT_EQ(session.evaluations(), 40u);  // the 10 partial results were never told
    EXPECT_TRUE(session.pending().empty());
    EXPECT_FALSE(session.tell(ids_of(batch), evaluate_all(batch), 0.0));

    PlanSessionSpec timed = spec("ga", 4000);
    timed.budget.max_wall_seconds = 5.0;
    PlanSession clocked(timed);
    EXPECT_EQ(clocked.check_wall_time(4.9), StopReason::none);
    batch = clocked.pending();
    EXPECT_TRUE(clocked.tell(ids_of(batch), evaluate_all(batch), 5.0));  // rule after the iteration
    EXPECT_EQ(clocked.stop_reason(), StopReason::max_wall_seconds);
    EXPECT_EQ(clocked.evaluations(), 40u);

    PlanSession unknown_id(spec("ga", 400));
    EXPECT_THROW(unknown_id.tell({40}, {CostBreakdown{}}, 0.0), Error);
    EXPECT_THROW(unknown_id.tell({0, 1}, {CostBreakdown{}}, 0.0), Error);
}

}  // namespace

namespace {

// Issue 20 item 4: results told in parts wait in the session; the completion hook sees the
// whole iteration in id order once, and what it corrects is what the optimiser ranks.
TEST(PlanSession, PartialTellsWaitInTheSessionAndTheCheckSeesTheWholeIteration) {
    PlanSession session(spec("ga", 2000));
    const std::vector<Candidate> batch = session.pending();
    ASSERT_GE(batch.size(), 4u);
    const std::vector<CostBreakdown> results = evaluate_all(batch);
    int calls = 0;
    const std::uint64_t forged = batch[1].id;
    const PlanSession::IterationCheck check = [&](const std::vector<std::uint64_t>& ids,
                                                  std::vector<CostBreakdown>& claims) {
        ++calls;
        ASSERT_EQ(ids.size(), batch.size());
        EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
        for (std::size_t k = 0; k < ids.size(); ++k) {
            if (ids[k] == forged) {
                claims[k].total = -1.0;  // the check's correction wins
            }
        }
    };
    // Second half first, then the first half: nothing reaches the optimiser before the end.
    const std::size_t half = batch.size() / 2;
    std::vector<std::uint64_t> ids = ids_of(batch);
    EXPECT_FALSE(session.tell({ids.begin() + half, ids.end()},
                              {results.begin() + half, results.end()}, 0.0, check));
    EXPECT_EQ(session.evaluations(), 0u);
    EXPECT_EQ(session.pending().size(), half);
    EXPECT_EQ(calls, 0);
    EXPECT_TRUE(session.tell({ids.begin(), ids.begin() + half},
                             {results.begin(), results.begin() + half}, 0.0, check));
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(session.evaluations(), batch.size());
    EXPECT_EQ(session.optimizer().best().cost, -1.0);
    EXPECT_EQ(session.optimizer().best().x, batch[1].x);
}

}  // namespace
