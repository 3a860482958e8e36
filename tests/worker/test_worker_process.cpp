// One `trajswarm worker --threads 2` process against this test acting as a minimal coordinator
// (DDS domain 210): late-joining Problems, bit-identical evaluations, batches it must not answer,
// revisions and disposal, heartbeats, and a clean SIGTERM exit.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/writer.hpp"
#include "worker_test_support.hpp"

namespace trajswarm::worker::test {
namespace {

using std::chrono::seconds;
using BatchKey = std::pair<std::string, std::uint64_t>;

constexpr int kDomain = 210;
constexpr char kWorkerName[] = "worker-under-test";
constexpr int kThreads = 2;

std::string scenario(const std::string& name) {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/" + name + ".yaml";
}

class SentBatches {
  public:
    explicit SentBatches(dds::Writer<trajswarm_idl::CandidateBatch>& writer) : writer_(writer) {}
    void send(const trajswarm_idl::CandidateBatch& batch, bool answer_expected) {
        writer_.write(batch);
        (answer_expected ? expected_ : unexpected_).push_back(batch);
    }
    std::set<BatchKey> expected_keys() const {
        std::set<BatchKey> keys;
        for (const auto& batch : expected_)
            keys.insert({batch.request_id(), batch.batch_id()});
        return keys;
    }
    const std::vector<trajswarm_idl::CandidateBatch>& expected() const { return expected_; }
    const std::vector<trajswarm_idl::CandidateBatch>& unexpected() const { return unexpected_; }

  private:
    dds::Writer<trajswarm_idl::CandidateBatch>& writer_;
    std::vector<trajswarm_idl::CandidateBatch> expected_, unexpected_;
};

TEST(WorkerProcess, ServesDiscoveredProblemsAndLeavesCleanly) {
    const ReferenceProblem two(scenario("two_obstacles"));
    const ReferenceProblem one(scenario("one_obstacle"));
    const std::map<std::string, const CostModel*> models = {{"req-two", &two.model},
                                                            {"req-one", &one.model}};

    TestCoordinator coordinator(kDomain);
    auto& problems = coordinator.problems;
    auto& evaluations = coordinator.evaluations;
    auto& statuses = coordinator.statuses;
    SentBatches batches(coordinator.batches);
    Random random(20240611);

    // Before the worker exists: its Problems must reach it (TRANSIENT_LOCAL). The batch cannot
    // (VOLATILE, nobody matched): it is neither expected nor forbidden.
    problems.write(make_problem("req-two", 1, two));
    problems.write(make_problem("req-one", 3, one));
    coordinator.batches.write(
        make_batch("req-two", 1, 999, "", random_candidates(two.model, random, 2, true), 0));

    ChildProcess worker(worker_command(kDomain, kThreads, kWorkerName));
    ASSERT_TRUE(worker.running());
    const auto started = Clock::now();
    ASSERT_TRUE(statuses.wait_for(kWorkerName, seconds(20), [](const auto&) { return true; }))
        << "no WorkerStatus from the worker";
    ASSERT_TRUE(coordinator.batches.wait_for_readers(1, seconds(20)));
    ASSERT_TRUE(evaluations.reader().wait_for_writers(1, seconds(20)));

    // Valid batches (assigned to the worker or to anyone) interleaved with ones it must not
    // answer; the valid ones after the bad ones show that it keeps serving.
    std::uint64_t next_candidate = 1;
    auto valid = [&](const std::string& request, std::uint64_t revision, std::uint64_t batch_id,
                     const std::string& assigned, std::size_t size, bool with_guess) {
        const CostModel& model = request == "req-one" ? one.model : two.model;
        auto batch = make_batch(request, revision, batch_id, assigned,
                                random_candidates(model, random, size, with_guess), next_candidate);
        next_candidate += 1000;
        return batch;
    };
    batches.send(valid("req-two", 1, 1, "", 1, true), true);  // the initial guess alone
    batches.send(valid("req-two", 1, 2, kWorkerName, 8, false), true);
    batches.send(valid("req-one", 3, 3, "", 5, true), true);
    batches.send(valid("req-two", 1, 100, "someone-else", 4, false), false);
    batches.send(valid("req-unknown", 1, 101, "", 3, false), false);
    auto short_values = valid("req-two", 1, 102, "", 3, false);
    short_values.values().pop_back();
    batches.send(short_values, false);
    auto wrong_dimension = valid("req-two", 1, 103, "", 3, false);
    wrong_dimension.dimension(wrong_dimension.dimension() - 1);
    wrong_dimension.values().resize(3 * wrong_dimension.dimension());
    batches.send(wrong_dimension, false);
    auto not_a_number = valid("req-two", 1, 104, "", 3, false);
    not_a_number.values()[5] = std::numeric_limits<double>::quiet_NaN();
    batches.send(not_a_number, false);
    batches.send(valid("req-one", 2, 105, "", 3, false), false);  // stale revision (3 is current)
    auto zero_weight = valid("req-two", 1, 108, "", 2, false);
    zero_weight.values()[30] = 0.0;  // a NURBS weight, outside [0.5, 2]
    batches.send(zero_weight, false);
    batches.send(valid("req-two", 1, 4, kWorkerName, 13, false), true);
    batches.send(valid("req-one", 3, 5, kWorkerName, 6, false), true);
    for (std::uint64_t id = 6; id <= 11; ++id)  // several in flight: ~2 x threads and more
        batches.send(valid(id % 2 ? "req-one" : "req-two", id % 2 ? 3 : 1, id, "", 4, false), true);

    evaluations.collect_until(batches.expected_keys(), seconds(30));

    // A new revision and a batch for it at once: the batch may arrive first and must wait.
    problems.write(make_problem("req-two", 2, two));
    batches.send(valid("req-two", 2, 20, "", 6, false), true);
    evaluations.collect_until(batches.expected_keys(), seconds(15));
    // Revision 2 is now cached: revision 1 is stale.
    batches.send(valid("req-two", 1, 106, "", 2, false), false);

    // A disposed Problem is forgotten.
    problems.dispose(make_problem("req-one", 3, one));
    std::this_thread::sleep_for(seconds(1));
    batches.send(valid("req-one", 3, 107, "", 2, false), false);
    batches.send(valid("req-two", 2, 21, kWorkerName, 3, false), true);
    evaluations.collect_until(batches.expected_keys(), seconds(15));
    evaluations.collect_for(seconds(1));  // late answers to batches that must not be answered

    std::uint64_t evaluated_candidates = 0;
    for (const auto& batch : batches.expected()) {
        const auto answers = evaluations.answers(batch.request_id(), batch.batch_id());
        ASSERT_EQ(answers.size(), 1u) << batch.request_id() << " batch " << batch.batch_id();
        const auto differences =
            check_evaluation(*answers[0], batch, *models.at(batch.request_id()), kWorkerName);
        EXPECT_TRUE(differences.empty())
            << batch.request_id() << " batch " << batch.batch_id() << ": " << differences.size()
            << " differences, first: " << differences.front();
        evaluated_candidates += batch.candidate_ids().size();
    }
    for (const auto& batch : batches.unexpected()) {
        EXPECT_TRUE(evaluations.answers(batch.request_id(), batch.batch_id()).empty())
            << batch.request_id() << " batch " << batch.batch_id() << " was answered";
    }
    // The batch written before the worker joined, if it got through at all, was evaluated right.
    for (const auto* early : evaluations.answers("req-two", 999)) {
        evaluated_candidates += early->candidate_ids().size();
        EXPECT_EQ(early->worker_id(), kWorkerName);
    }
    EXPECT_EQ(evaluations.received().size(),
              batches.expected().size() + evaluations.answers("req-two", 999).size());

    // Clean stop: "stopping", disposal, exit code 0.
    worker.send_signal(SIGTERM);
    const auto exit_code = worker.wait(seconds(20));
    const double lifetime = std::chrono::duration<double>(Clock::now() - started).count();
    ASSERT_TRUE(exit_code.has_value()) << "the worker did not exit after SIGTERM";
    EXPECT_EQ(*exit_code, 0);
    EXPECT_TRUE(statuses.wait_for(
        kWorkerName, seconds(5),
        [](const trajswarm_idl::WorkerStatus& s) { return s.state() == "stopping"; }));
    EXPECT_TRUE(statuses.disposed(kWorkerName)) << "WorkerStatus instance not disposed";

    // Heartbeats: every 0.5 s with an increasing sequence number and plausible figures.
    const auto heartbeats = statuses.samples(kWorkerName);
    ASSERT_GE(heartbeats.size(), 2u);
    EXPECT_GE(static_cast<double>(heartbeats.size()), 0.5 * lifetime / 0.5)
        << heartbeats.size() << " heartbeats in " << lifetime << " s";
    EXPECT_LE(static_cast<double>(heartbeats.size()), 1.5 * lifetime / 0.5 + 3);
    bool evaluating_seen = false;
    for (std::size_t i = 0; i < heartbeats.size(); ++i) {
        const auto& h = heartbeats[i];
        EXPECT_EQ(h.worker_id(), kWorkerName);
        EXPECT_EQ(h.threads(), static_cast<std::uint32_t>(kThreads));
        EXPECT_GE(h.load(), 0.0);
        EXPECT_LE(h.load(), 1.0);
        EXPECT_GE(h.evaluations_per_second(), 0.0);
        EXPECT_TRUE(h.state() == "idle" || h.state() == "evaluating" ||
                    (h.state() == "stopping" && i + 1 == heartbeats.size()))
            << "heartbeat " << i << " state '" << h.state() << "'";
        evaluating_seen = evaluating_seen || h.state() == "evaluating";
        if (i > 0) {
            EXPECT_GT(h.heartbeat_seq(), heartbeats[i - 1].heartbeat_seq());
            EXPECT_GE(h.evaluations_done(), heartbeats[i - 1].evaluations_done());
        }
    }
    EXPECT_TRUE(evaluating_seen);
    const auto& last = heartbeats.back();
    EXPECT_EQ(last.state(), "stopping");
    // Every evaluation it made was for a batch it answered, and each exactly once.
    EXPECT_EQ(last.evaluations_done(), evaluated_candidates);
    // A capacity estimate from real evaluations: two_obstacles takes ~70 us per evaluation on
    // this machine; anything between 200/s and 10^6/s per thread is plausible.
    EXPECT_GT(last.evaluations_per_second(), 200.0 * kThreads);
    EXPECT_LT(last.evaluations_per_second(), 1e6 * kThreads);
    clean_shared_memory();
}

}  // namespace
}  // namespace trajswarm::worker::test
