// The coordinator's batch scheduling: splitting, dispatch, deadlines and re-issue, duplicates and
// foreign answers, whatever the answer order (the results themselves wait in the PlanSession).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <string>

#include "coordinator/batch_scheduler.hpp"
#include "trajswarm/core/error.hpp"

using namespace trajswarm;
using namespace trajswarm::coordinator;

namespace {

// Batches of 5 candidates with a 1 s minimum deadline: the deadline tests' set-up.
SchedulerConfig batches_of_five() {
    SchedulerConfig config;
    config.batch_size = 5;
    config.min_deadline_seconds = 1.0;
    return config;
}

std::vector<Candidate> candidates(std::size_t n, std::uint64_t first_id = 100) {
    std::vector<Candidate> out;
    for (std::size_t i = 0; i < n; ++i)
        out.push_back({first_id + i, {double(i), double(i) * 2}});
    return out;
}

}  // namespace

TEST(BatchScheduler, SplitsIntoBatchesAndCompletesOnceEveryBatchIsAnswered) {
    SchedulerConfig config;
    config.batch_size = 16;
    BatchScheduler s(config);
    s.start_iteration(3, candidates(40), 7);
    EXPECT_EQ(s.undispatched(), 3u);  // 16 + 16 + 8
    std::vector<WorkBatch> sent;
    while (const WorkBatch* b = s.dispatch("w1", 0.0))
        sent.push_back(*b);
    ASSERT_EQ(sent.size(), 3u);
    EXPECT_EQ(sent[0].batch_id, 7u);
    EXPECT_EQ(sent[2].candidate_ids.size(), 8u);
    EXPECT_EQ(sent[1].values.size(), 32u);
    EXPECT_EQ(sent[1].values[2], 17.0);  // candidate 17's first coordinate
    EXPECT_EQ(s.next_batch_id(), 10u);
    // The batches hold every candidate once, in id order.
    std::vector<std::uint64_t> all;
    for (const WorkBatch& b : sent)
        all.insert(all.end(), b.candidate_ids.begin(), b.candidate_ids.end());
    ASSERT_EQ(all.size(), 40u);
    for (std::size_t i = 0; i < all.size(); ++i)
        EXPECT_EQ(all[i], 100 + i);
    // Answer in reverse order, with shuffled ids inside a batch: the ids are matched as a set.
    std::mt19937 rng(1);
    for (auto it = sent.rbegin(); it != sent.rend(); ++it) {
        std::vector<std::uint64_t> ids = it->candidate_ids;
        std::shuffle(ids.begin(), ids.end(), rng);
        EXPECT_FALSE(s.iteration_complete());
        EXPECT_EQ(s.outstanding("w1"), static_cast<std::size_t>(sent.rend() - it));
        EXPECT_TRUE(s.record(it->batch_id, ids, 0.1));
    }
    EXPECT_TRUE(s.iteration_complete());
    EXPECT_EQ(s.outstanding("w1"), 0u);
}

TEST(BatchScheduler, AnswersNamingOtherCandidatesAreRefused) {
    BatchScheduler s(batches_of_five());
    s.start_iteration(0, candidates(10), 0);
    const WorkBatch a = *s.dispatch("w1", 0.0);
    const WorkBatch b = *s.dispatch("w1", 0.0);
    std::vector<std::uint64_t> fewer(a.candidate_ids.begin(), a.candidate_ids.end() - 1);
    EXPECT_FALSE(s.record(a.batch_id, fewer, 0.1));
    std::vector<std::uint64_t> repeated = a.candidate_ids;
    repeated[1] = repeated[0];
    EXPECT_FALSE(s.record(a.batch_id, repeated, 0.1));
    EXPECT_FALSE(s.record(a.batch_id, b.candidate_ids, 0.1));  // the other batch's candidates
    EXPECT_EQ(s.outstanding("w1"), 2u);
    EXPECT_TRUE(s.record(a.batch_id, a.candidate_ids, 0.1));
    EXPECT_FALSE(s.iteration_complete());
    EXPECT_TRUE(s.record(b.batch_id, b.candidate_ids, 0.1));
    EXPECT_TRUE(s.iteration_complete());
}

TEST(BatchScheduler, DuplicatesAndForeignAnswersAreIgnored) {
    BatchScheduler s;
    s.start_iteration(0, candidates(10), 0);
    const WorkBatch b = *s.dispatch("w1", 0.0);
    EXPECT_TRUE(s.record(b.batch_id, b.candidate_ids, 0.1));
    EXPECT_FALSE(s.record(b.batch_id, b.candidate_ids, 0.1));  // duplicate
    EXPECT_FALSE(s.record(999, b.candidate_ids, 0.1));         // unknown batch
    std::vector<std::uint64_t> wrong = b.candidate_ids;
    wrong[0] = 12345;
    EXPECT_FALSE(s.record(b.batch_id, wrong, 0.1));
    EXPECT_TRUE(s.iteration_complete());
    // A late answer to the previous iteration's batch after a new iteration started.
    s.start_iteration(1, candidates(10, 200), s.next_batch_id());
    EXPECT_FALSE(s.record(b.batch_id, b.candidate_ids, 0.1));
}

TEST(BatchScheduler, OverdueBatchGoesToAnotherWorkerAndFirstAnswerWins) {
    BatchScheduler s(batches_of_five());
    s.start_iteration(0, candidates(10), 0);
    const WorkBatch a = *s.dispatch("w1", 0.0);
    const WorkBatch b = *s.dispatch("w1", 0.0);
    EXPECT_EQ(s.dispatch("w2", 0.5), nullptr);  // nothing new, nothing overdue
    EXPECT_EQ(s.outstanding("w1"), 2u);
    EXPECT_TRUE(s.record(a.batch_id, a.candidate_ids, 0.05));
    // w1 dies holding b; after its deadline b is re-issued to w2.
    const WorkBatch* again = s.dispatch("w2", 10.0);
    ASSERT_NE(again, nullptr);
    EXPECT_EQ(again->batch_id, b.batch_id);
    EXPECT_EQ(again->assigned_worker, "w2");
    EXPECT_EQ(again->attempts, 2);
    EXPECT_EQ(s.reissued(), 1);
    EXPECT_TRUE(s.record(b.batch_id, b.candidate_ids, 0.05));
    EXPECT_FALSE(s.record(b.batch_id, b.candidate_ids, 0.05));  // w1's late answer
    EXPECT_TRUE(s.iteration_complete());
}

TEST(BatchScheduler, ReleasedWorkerBatchesAreDueImmediately) {
    BatchScheduler s;
    s.start_iteration(0, candidates(20), 0);
    const WorkBatch a = *s.dispatch("w1", 0.0);
    s.release_worker("w1");
    const WorkBatch* again = s.dispatch("w2", 0.0);
    ASSERT_NE(again, nullptr);
    // First the never-sent batch, then the released one.
    EXPECT_NE(again->batch_id, a.batch_id);
    const WorkBatch* released = s.dispatch("w2", 0.0);
    ASSERT_NE(released, nullptr);
    EXPECT_EQ(released->batch_id, a.batch_id);
}

TEST(BatchScheduler, DeadlineFollowsMeasuredSpeed) {
    SchedulerConfig config;
    config.batch_size = 10;
    config.min_deadline_seconds = 0.5;
    config.deadline_factor = 4.0;
    BatchScheduler s(config);
    s.start_iteration(0, candidates(100), 0);
    for (int i = 0; i < 10; ++i) {
        const WorkBatch b = *s.dispatch("w", 0.0);
        // 10 candidates in 2 s: 0.2 s each.
        s.record(b.batch_id, b.candidate_ids, 2.0);
    }
    EXPECT_NEAR(s.seconds_per_candidate(), 0.2, 0.01);
    EXPECT_NEAR(s.deadline_seconds(10), 8.0, 0.5);
    EXPECT_GE(s.deadline_seconds(1), 0.5);
    EXPECT_THROW(BatchScheduler(SchedulerConfig{0, 1, 1, 1, 0, 0}), Error);  // automatic, no size
}

TEST(BatchScheduler, AutomaticBatchSizeGivesEachWorkerThreadItsShare) {
    SchedulerConfig config;
    config.batch_size = 0;  // automatic: 1 batch per thread, at most 64 candidates
    BatchScheduler s(config);
    EXPECT_EQ(s.batch_size_for(64, 1), 64u);
    EXPECT_EQ(s.batch_size_for(64, 2), 32u);
    EXPECT_EQ(s.batch_size_for(65, 2), 33u);   // rounded up: never more than 1 per thread
    EXPECT_EQ(s.batch_size_for(256, 1), 64u);  // capped
    EXPECT_EQ(s.batch_size_for(256, 2), 64u);  // capped: 2 per thread
    EXPECT_EQ(s.batch_size_for(3, 8), 1u);
    EXPECT_EQ(s.batch_size_for(10, 0), 10u);  // no worker yet: sized as for one thread

    s.start_iteration(0, candidates(64), 0, 2);
    std::vector<std::size_t> sizes;
    std::vector<std::uint64_t> all_ids;
    while (const WorkBatch* b = s.dispatch("w1", 0.0)) {
        sizes.push_back(b->candidate_ids.size());
        all_ids.insert(all_ids.end(), b->candidate_ids.begin(), b->candidate_ids.end());
    }
    EXPECT_EQ(sizes, (std::vector<std::size_t>{32, 32}));
    ASSERT_EQ(all_ids.size(), 64u);
    EXPECT_TRUE(std::is_sorted(all_ids.begin(), all_ids.end()));

    // Two batches per thread, as configured.
    SchedulerConfig two = config;
    two.batches_per_thread = 2;
    EXPECT_EQ(BatchScheduler(two).batch_size_for(64, 2), 16u);

    // A fixed size ignores the thread count.
    config.batch_size = 5;
    EXPECT_EQ(BatchScheduler(config).batch_size_for(64, 2), 5u);
    config.batch_size = 0;
    config.max_batch_size = 0;
    EXPECT_THROW(BatchScheduler{config}, Error);
}

// The coordinator first offers overdue batches with own_overdue = false, so that a worker with
// room to spare is not handed back the batch it let pass its deadline while another could take it.
TEST(BatchScheduler, OverdueBatchIsNotOfferedBackToItsHolderWhenAskedNotTo) {
    BatchScheduler s(batches_of_five());
    s.start_iteration(0, candidates(10), 0);
    const WorkBatch lost = *s.dispatch("deaf", 0.0);
    const WorkBatch answered = *s.dispatch("good", 0.0);
    EXPECT_TRUE(s.record(answered.batch_id, answered.candidate_ids, 0.1));
    EXPECT_EQ(s.dispatch("deaf", 5.0, DispatchPass::kOthersShares),
              nullptr);  // its own overdue batch only
    const WorkBatch* taken = s.dispatch("good", 5.0, DispatchPass::kOthersShares);
    ASSERT_NE(taken, nullptr);
    EXPECT_EQ(taken->batch_id, lost.batch_id);
    EXPECT_EQ(taken->overdue_holder, "deaf");
    // Overdue again, and only its holder left: with own_overdue (the default) it gets it back.
    const WorkBatch* back = s.dispatch("good", 20.0);
    ASSERT_NE(back, nullptr);
    EXPECT_EQ(back->batch_id, lost.batch_id);
    EXPECT_TRUE(back->overdue_holder.empty());
}

TEST(BatchScheduler, ReissuedBatchNamesTheWorkerThatLetItPassItsDeadline) {
    BatchScheduler s(batches_of_five());
    s.start_iteration(0, candidates(10), 0);
    const WorkBatch first = *s.dispatch("deaf", 0.0);
    const WorkBatch second = *s.dispatch("good", 0.0);
    EXPECT_TRUE(first.overdue_holder.empty());
    // Before the deadline nothing is due; the outstanding batch is the first one sent.
    EXPECT_EQ(s.dispatch("good", 0.5), nullptr);
    ASSERT_NE(s.outstanding_batch(), nullptr);
    EXPECT_EQ(s.outstanding_batch()->batch_id, first.batch_id);
    EXPECT_TRUE(s.record(second.batch_id, second.candidate_ids, 0.1));
    // Past the deadline the deaf worker's batch goes to the good one, naming the deaf one.
    const WorkBatch* again = s.dispatch("good", 5.0);
    ASSERT_NE(again, nullptr);
    EXPECT_EQ(again->batch_id, first.batch_id);
    EXPECT_EQ(again->overdue_holder, "deaf");
    EXPECT_EQ(again->assigned_worker, "good");
    EXPECT_TRUE(s.record(again->batch_id, again->candidate_ids, 0.1));
    EXPECT_EQ(s.outstanding_batch(), nullptr);
    EXPECT_TRUE(s.iteration_complete());
}

namespace {

// Dispatches every batch of the iteration as the coordinator does (each worker its own share
// first, then anyone's); answers each batch at once as a pool of `threads` would: each candidate
// takes `seconds_per_candidate[worker]` on one thread, the batch's candidates spread over the
// threads. Returns candidates per worker.
std::map<std::string, std::size_t> run_iteration(
    BatchScheduler& s, const std::vector<WorkerSlot>& workers,
    const std::map<std::string, double>& seconds_per_candidate, std::uint64_t iteration) {
    s.start_iteration(iteration, candidates(64, 1000 * iteration), s.next_batch_id(), workers);
    std::map<std::string, std::size_t> taken;
    std::vector<std::uint64_t> all_ids;
    for (const DispatchPass pass : {DispatchPass::kOwnShare, DispatchPass::kAnyOverdue}) {
        bool sent = true;
        while (sent) {
            sent = false;
            for (const WorkerSlot& w : workers) {
                const WorkBatch* b = s.dispatch(w.worker, 0.0, pass);
                if (b == nullptr)
                    continue;
                sent = true;
                EXPECT_EQ(b->intended_worker, w.worker);
                const std::size_t n = b->candidate_ids.size();
                taken[w.worker] += n;
                all_ids.insert(all_ids.end(), b->candidate_ids.begin(), b->candidate_ids.end());
                const double rounds = static_cast<double>((n + w.threads - 1) / w.threads);
                const double seconds = seconds_per_candidate.at(w.worker) * rounds;
                EXPECT_TRUE(s.record(b->batch_id, b->candidate_ids, seconds, w.worker, w.threads));
            }
        }
    }
    EXPECT_TRUE(s.iteration_complete());
    std::sort(all_ids.begin(), all_ids.end());
    EXPECT_EQ(all_ids, [&] {
        std::vector<std::uint64_t> ids;
        for (const Candidate& c : candidates(64, 1000 * iteration))
            ids.push_back(c.id);
        return ids;
    }());
    return taken;
}

}  // namespace

TEST(BatchScheduler, SharesFollowEachWorkersMeasuredSpeed) {
    SchedulerConfig config;
    config.batch_size = 0;
    BatchScheduler s(config);
    const std::vector<WorkerSlot> two = {{"fast", 1}, {"slow", 1}};
    const std::map<std::string, double> speed = {{"fast", 0.001}, {"slow", 0.004}};
    // Nothing measured yet: equal shares, as by thread count.
    auto taken = run_iteration(s, two, speed, 1);
    EXPECT_EQ(taken["fast"], 32u);
    EXPECT_EQ(taken["slow"], 32u);
    EXPECT_DOUBLE_EQ(s.worker_thread_seconds_per_candidate("fast"), 0.001);
    EXPECT_DOUBLE_EQ(s.worker_thread_seconds_per_candidate("slow"), 0.004);
    EXPECT_EQ(s.worker_thread_seconds_per_candidate("never"), 0.0);
    // Measured 4x faster: 1 each, then 62 split 4:1 = 49.6 / 12.4 -> 50 / 12.
    taken = run_iteration(s, two, speed, 2);
    EXPECT_EQ(taken["fast"], 51u);
    EXPECT_EQ(taken["slow"], 13u);

    // Speeds within 5% of each other count as equal: shares by threads again.
    BatchScheduler close(config);
    const std::map<std::string, double> similar = {{"fast", 0.001}, {"slow", 0.00104}};
    run_iteration(close, two, similar, 1);
    taken = run_iteration(close, two, similar, 2);
    EXPECT_EQ(taken["fast"], 32u);
    EXPECT_EQ(taken["slow"], 32u);
    // 20% slower from now on: the average follows over about 10 batches.
    const std::map<std::string, double> apart = {{"fast", 0.001}, {"slow", 0.0012}};
    for (std::uint64_t i = 3; i < 30; ++i)
        taken = run_iteration(close, two, apart, i);
    EXPECT_EQ(taken["fast"], 35u);  // 1 + 62 x 1000 / (1000 + 840) = 34.7, rounded up
    EXPECT_EQ(taken["slow"], 29u);

    // A worker not measured yet counts as its threads at the measured workers' mean speed
    // per thread: "new" with 2 threads is worth 2 x the mean of 1000 and 250 candidates/s.
    const std::vector<WorkerSlot> three = {{"fast", 1}, {"slow", 1}, {"new", 2}};
    s.start_iteration(3, candidates(64, 3000), s.next_batch_id(), three);
    std::map<std::string, std::size_t> planned;
    std::map<std::string, std::size_t> batches;
    while (const WorkBatch* b = s.dispatch("anyone", 0.0)) {  // takes the others' in turn
        planned[b->intended_worker] += b->candidate_ids.size();
        ++batches[b->intended_worker];
    }
    // Weights 1000 : 250 : 1250 of 61 after one each: 24.4, 6.1, 30.5 -> 24, 6, 31 (+1 each).
    EXPECT_EQ(planned["fast"], 25u);
    EXPECT_EQ(planned["slow"], 7u);
    EXPECT_EQ(planned["new"], 32u);
    EXPECT_EQ(batches["new"], 2u);  // one per thread
    EXPECT_EQ(batches["fast"], 1u);
}

TEST(BatchScheduler, MultiThreadWorkersAreMeasuredPerThread) {
    SchedulerConfig config;
    config.batch_size = 0;
    BatchScheduler s(config);
    // Two 8-thread workers, the second 10% slower per thread. A share of 32 is 8 batches of 4:
    // each batch's 4 candidates run at once, so its wall time is one candidate's time.
    const std::vector<WorkerSlot> two = {{"a", 8}, {"b", 8}};
    const std::map<std::string, double> speed = {{"a", 0.001}, {"b", 0.0011}};
    auto taken = run_iteration(s, two, speed, 1);
    EXPECT_EQ(taken["a"], 32u);
    EXPECT_DOUBLE_EQ(s.worker_thread_seconds_per_candidate("a"), 0.001);
    EXPECT_DOUBLE_EQ(s.worker_thread_seconds_per_candidate("b"), 0.0011);
    // 8000 : 7273 per second: 1 + 32.5 and 1 + 29.5 -> 33 / 31, and it stays there.
    for (std::uint64_t i = 2; i < 6; ++i) {
        taken = run_iteration(s, two, speed, i);
        EXPECT_EQ(taken["a"], 33u) << "iteration " << i;
        EXPECT_EQ(taken["b"], 31u) << "iteration " << i;
    }
    EXPECT_NEAR(s.worker_thread_seconds_per_candidate("a"), 0.001, 1e-12);

    // A single-thread worker next to an 8-thread one of the same speed per thread: 8 : 1.
    BatchScheduler mixed(config);
    const std::vector<WorkerSlot> uneven = {{"eight", 8}, {"one", 1}};
    const std::map<std::string, double> same = {{"eight", 0.001}, {"one", 0.001}};
    for (std::uint64_t i = 1; i < 5; ++i) {
        taken = run_iteration(mixed, uneven, same, i);
        EXPECT_EQ(taken["eight"], 56u) << "iteration " << i;  // 1 + 55.1, 1 + 6.9
        EXPECT_EQ(taken["one"], 8u) << "iteration " << i;
    }
}

TEST(BatchScheduler, EveryWorkerKeepsACandidateAndOthersTakeUnsentShares) {
    SchedulerConfig config;
    config.batch_size = 0;
    BatchScheduler s(config);
    const std::vector<WorkerSlot> two = {{"fast", 1}, {"crawling", 1}};
    const std::map<std::string, double> speed = {{"fast", 0.001}, {"crawling", 10.0}};
    run_iteration(s, two, speed, 1);
    // 10,000 x slower still gets one candidate, so that its speed stays measured.
    auto taken = run_iteration(s, two, speed, 2);
    EXPECT_EQ(taken["crawling"], 1u);
    EXPECT_EQ(taken["fast"], 63u);

    // A worker asking again takes its own batch first, then another worker's unsent one.
    s.start_iteration(3, candidates(64, 3000), s.next_batch_id(), two);
    const WorkBatch* own = s.dispatch("fast", 0.0);
    ASSERT_NE(own, nullptr);
    EXPECT_EQ(own->intended_worker, "fast");
    const WorkBatch* other = s.dispatch("fast", 0.0);
    ASSERT_NE(other, nullptr);
    EXPECT_EQ(other->intended_worker, "crawling");
    EXPECT_EQ(s.dispatch("fast", 0.0), nullptr);

    // Asked not to take another's share, it gets nothing more.
    s.start_iteration(4, candidates(64, 4000), s.next_batch_id(), two);
    ASSERT_NE(s.dispatch("fast", 0.0, DispatchPass::kOwnShare), nullptr);
    EXPECT_EQ(s.dispatch("fast", 0.0, DispatchPass::kOwnShare), nullptr);
    EXPECT_NE(s.dispatch("crawling", 0.0, DispatchPass::kOwnShare), nullptr);

    // Fewer candidates than workers: the first workers get one each.
    s.start_iteration(5, candidates(1, 5000), s.next_batch_id(), two);
    EXPECT_EQ(s.undispatched(), 1u);
    const WorkBatch* single = s.dispatch("crawling", 0.0);
    ASSERT_NE(single, nullptr);
    EXPECT_EQ(single->candidate_ids.size(), 1u);

    // A bogus evaluation time (far too small, as a broken worker could send) is floored: the
    // shares stay finite and cover every candidate once.
    BatchScheduler bogus(config);
    run_iteration(bogus, two, {{"fast", 1e-300}, {"crawling", 0.001}}, 1);
    taken = run_iteration(bogus, two, {{"fast", 0.001}, {"crawling", 0.001}}, 2);
    EXPECT_EQ(taken["fast"] + taken["crawling"], 64u);
    EXPECT_GE(taken["crawling"], 1u);

    // A fixed batch size ignores the speeds.
    config.batch_size = 16;
    BatchScheduler fixed(config);
    fixed.start_iteration(0, candidates(64), 0, two);
    EXPECT_EQ(fixed.undispatched(), 4u);
    // Large shares are cut at max_batch_size: 256 candidates, 2 single-thread workers.
    SchedulerConfig automatic;
    automatic.batch_size = 0;
    BatchScheduler big(automatic);
    big.start_iteration(0, candidates(256), 0, two);
    std::vector<std::size_t> sizes;
    while (const WorkBatch* b = big.dispatch("fast", 0.0))
        sizes.push_back(b->candidate_ids.size());
    EXPECT_EQ(sizes, (std::vector<std::size_t>{64, 64, 64, 64}));
}
