// Workers joining and leaving (DDS domain 211): two `trajswarm worker --threads 1` processes get
// batches assigned alternately and each answers exactly its own; then one leaves (SIGTERM) and a
// third joins late, receives the Problem published long before, and serves with the other.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/writer.hpp"
#include "worker_test_support.hpp"

namespace trajswarm::worker::test {
namespace {

using std::chrono::seconds;

constexpr int kDomain = 211;
constexpr char kRequest[] = "req-pair";

struct Round {
    std::vector<trajswarm_idl::CandidateBatch> batches;
    std::set<std::pair<std::string, std::uint64_t>> keys() const {
        std::set<std::pair<std::string, std::uint64_t>> out;
        for (const auto& b : batches)
            out.insert({b.request_id(), b.batch_id()});
        return out;
    }
};

// `count` batches of 4 candidates assigned alternately to `assignees`, from batch id `first_id`.
Round send_round(dds::Writer<trajswarm_idl::CandidateBatch>& writer, const CostModel& model,
                 Random& random, const std::vector<std::string>& assignees, std::uint64_t first_id,
                 std::size_t count) {
    Round round;
    for (std::size_t i = 0; i < count; ++i) {
        round.batches.push_back(
            make_batch(kRequest, 1, first_id + i, assignees[i % assignees.size()],
                       random_candidates(model, random, 4, i == 0), 100 * (first_id + i)));
        writer.write(round.batches.back());
    }
    return round;
}

void expect_each_answered_by_its_assignee(const Round& round, const EvaluationCollector& results,
                                          const CostModel& model) {
    for (const auto& batch : round.batches) {
        const auto answers = results.answers(batch.request_id(), batch.batch_id());
        ASSERT_EQ(answers.size(), 1u)
            << "batch " << batch.batch_id() << " for " << batch.assigned_worker();
        const auto differences =
            check_evaluation(*answers[0], batch, model, batch.assigned_worker());
        EXPECT_TRUE(differences.empty())
            << "batch " << batch.batch_id() << ": first difference " << differences.front();
    }
}

// Matching is seen separately per endpoint: wait until a departed worker's endpoints are gone.
template <typename Counted>
bool wait_for_exactly(const Counted& count, std::size_t expected,
                      std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (count() != expected) {
        if (Clock::now() >= deadline)
            return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
}

void start_and_wait(std::unique_ptr<ChildProcess>& child, const std::string& name,
                    const StatusLog& statuses) {
    child = std::make_unique<ChildProcess>(worker_command(kDomain, 1, name));
    ASSERT_TRUE(child->running());
    ASSERT_TRUE(statuses.wait_for(name, seconds(20), [](const auto&) { return true; }))
        << "no heartbeat from " << name;
}

TEST(WorkerPair, BatchesAreAnsweredByTheirAssigneesAsWorkersComeAndGo) {
    const ReferenceProblem reference(std::string(TRAJSWARM_DEPLOY_DIR) +
                                     "/scenarios/two_obstacles.yaml");
    TestCoordinator coordinator(kDomain);
    auto& problems = coordinator.problems;
    auto& batches = coordinator.batches;
    auto& results = coordinator.evaluations;
    auto& statuses = coordinator.statuses;
    Random random(77);
    problems.write(make_problem(kRequest, 1, reference));

    std::unique_ptr<ChildProcess> a, b, c;
    start_and_wait(a, "pair-a", statuses);
    start_and_wait(b, "pair-b", statuses);
    ASSERT_TRUE(batches.wait_for_readers(2, seconds(20)));
    ASSERT_TRUE(results.reader().wait_for_writers(2, seconds(20)));

    const Round first = send_round(batches, reference.model, random, {"pair-a", "pair-b"}, 1, 10);
    results.collect_until(first.keys(), seconds(30));
    expect_each_answered_by_its_assignee(first, results, reference.model);

    // Unassigned: any worker may answer (here both do, and the answers agree bit for bit).
    const auto open =
        make_batch(kRequest, 1, 50, "", random_candidates(reference.model, random, 3, false), 5000);
    batches.write(open);
    results.collect_until({{kRequest, 50}}, seconds(15));
    results.collect_for(seconds(1));
    const auto open_answers = results.answers(kRequest, 50);
    ASSERT_GE(open_answers.size(), 1u);
    for (const auto* answer : open_answers) {
        EXPECT_TRUE(answer->worker_id() == "pair-a" || answer->worker_id() == "pair-b");
        EXPECT_TRUE(check_evaluation(*answer, open, reference.model, answer->worker_id()).empty());
    }

    // pair-a leaves; pair-c joins late and still gets the Problem (TRANSIENT_LOCAL).
    a->send_signal(SIGTERM);
    const auto a_exit = a->wait(seconds(20));
    ASSERT_TRUE(a_exit.has_value());
    EXPECT_EQ(*a_exit, 0);
    EXPECT_TRUE(statuses.wait_for("pair-a", seconds(5), [](const trajswarm_idl::WorkerStatus& s) {
        return s.state() == "stopping";
    }));
    ASSERT_TRUE(wait_for_exactly([&] { return batches.matched_readers(); }, 1, seconds(10)));
    ASSERT_TRUE(
        wait_for_exactly([&] { return results.reader().matched_writers(); }, 1, seconds(10)));
    start_and_wait(c, "pair-c", statuses);
    ASSERT_TRUE(batches.wait_for_readers(2, seconds(20)));
    ASSERT_TRUE(results.reader().wait_for_writers(2, seconds(20)));
    const Round second = send_round(batches, reference.model, random, {"pair-c", "pair-b"}, 100, 8);
    // Batches for the worker that left are not answered by anyone.
    const Round orphans = send_round(batches, reference.model, random, {"pair-a"}, 200, 2);
    results.collect_until(second.keys(), seconds(30));
    results.collect_for(seconds(1));
    expect_each_answered_by_its_assignee(second, results, reference.model);
    for (const auto& batch : orphans.batches)
        EXPECT_TRUE(results.answers(kRequest, batch.batch_id()).empty());

    for (auto* worker : {b.get(), c.get()})
        worker->send_signal(SIGTERM);
    for (auto* worker : {b.get(), c.get()}) {
        const auto code = worker->wait(seconds(20));
        ASSERT_TRUE(code.has_value());
        EXPECT_EQ(*code, 0);
    }
    for (const char* name : {"pair-a", "pair-b", "pair-c"}) {
        const auto heartbeats = statuses.samples(name);
        ASSERT_FALSE(heartbeats.empty()) << name;
        EXPECT_EQ(heartbeats.back().state(), "stopping") << name;
        EXPECT_EQ(heartbeats.back().threads(), 1u) << name;
        EXPECT_GT(heartbeats.back().evaluations_done(), 0u) << name;
    }
    clean_shared_memory();
}

}  // namespace
}  // namespace trajswarm::worker::test
