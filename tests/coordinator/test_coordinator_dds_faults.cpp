// Faults of the distributed planner, as processes of the real `trajswarm` binary: a silent worker,
// workers killed mid-run and a coordinator killed and restarted change nothing in the result but
// its timing (the reference is `trajswarm plan --in-process` with the same arguments).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "coordinator_dds_fixture.hpp"
#include "coordinator_test_support.hpp"

namespace trajswarm::coordinator::test {
namespace {

using Faults = CoordinatorDds;

// A worker that sends heartbeats but never hears a batch (its readers never matched): the first
// batch it is given passes its deadline and goes elsewhere; from then on it only gets duplicate
// probes, so the request is delayed once (about a deadline), not at every iteration.
TEST_F(Faults, SilentWorkerOnlyDelaysTheRequestOnce) {
    constexpr int kDomain = 227;
    PlanArguments plan = plan_arguments("pso", 3, 6000);  // 200 iterations of 30
    reference(plan, "reference");
    Process& coordinator = start_coordinator(kDomain);
    start_workers(kDomain, coordinator, 1, 1);
    start("silent", {TRAJSWARM_SILENT_WORKER_PATH, "--domain", std::to_string(kDomain), "--profile",
                     std::string(TRAJSWARM_DEPLOY_DIR) + "/dds/loopback.xml", "--name", "silent"});
    ASSERT_TRUE(wait_until(
        [&] { return coordinator.err().find("worker 'silent' joined") != std::string::npos; },
        seconds(20)))
        << tail(coordinator.err());
    // Past the join grace (1 s) the silent worker is sent batches like any other.
    std::this_thread::sleep_for(milliseconds(1500));
    plan.out = path("dds_silent");
    plan.request_id = "silent-1";
    Process& client = start("dds_silent_plan", distributed_plan_command(kDomain, plan));
    double taken = 0;
    ASSERT_EQ(finish(client, &taken), std::optional<int>(0)) << tail(client.err());
    expect_same_files("reference", "dds_silent");
    const std::string log = coordinator.err();
    EXPECT_NE(log.find("worker 'silent' let batch"), std::string::npos) << tail(log);
    EXPECT_NE(log.find("request 'silent-1' answered by w1="), std::string::npos) << tail(log);
    // Waiting a deadline (>= 1 s) at each of the 200 iterations would take minutes.
    EXPECT_LT(taken, 40.0);
    std::printf("[timing] with a silent worker: %llu evaluations in %.2f s (client process)\n",
                static_cast<unsigned long long>(plan.max_evaluations), taken);
}

TEST_F(Faults, WorkerKilledAtTwoMomentsChangesNothing) {
    constexpr int kDomain = 222;
    PlanArguments plan = plan_arguments("pso", 5, 30000);
    reference(plan, "reference");
    Process& coordinator = start_coordinator(kDomain);
    start_workers(kDomain, coordinator, 1, 3);
    // Early (about 10% of the budget) and late (about 70%): a different worker each time.
    const std::vector<std::pair<int, std::uint64_t>> kills = {{1, 3000}, {2, 21000}};
    int run = 0;
    for (const auto& [victim, at] : kills) {
        ++run;
        const std::string name = "dds_kill_" + std::to_string(run);
        plan.out = path(name);
        plan.request_id = "kill-" + std::to_string(run);
        Process& watch = start_watch(kDomain, name + "_watch", plan.request_id);
        Process& client = start(name + "_plan", distributed_plan_command(kDomain, plan));
        ASSERT_TRUE(wait_until([&] { return progress_evaluations(watch) >= at; }, seconds(60)));
        workers_[victim]->kill_now();
        const std::uint64_t killed_at = progress_evaluations(watch);
        double taken = 0;
        ASSERT_EQ(finish(client, &taken), std::optional<int>(0)) << tail(client.err());
        expect_same_files("reference", name);
        // The coordinator noticed: by the heartbeat timeout, or (often first, and possibly the
        // only sign before the request ends) by a batch of the victim's passing its deadline.
        const std::string victim_name = "worker 'w" + std::to_string(victim) + "'";
        const std::string log = coordinator.err();
        EXPECT_TRUE(log.find(victim_name + " lost") != std::string::npos ||
                    log.find(victim_name + " let batch") != std::string::npos)
            << tail(log);
        std::printf(
            "[timing] worker w%d killed at %llu evaluations; the request finished %.2f s "
            "after the client started\n",
            victim, static_cast<unsigned long long>(killed_at), taken);
        if (run == 1)
            start_workers(kDomain, coordinator, 4, 1);  // a replacement joins
    }
}

TEST_F(Faults, CoordinatorKilledAndRestartedResumesFromItsCheckpoint) {
    constexpr int kDomain = 223;
    PlanArguments plan = plan_arguments("ga", 9, 20000);
    reference(plan, "reference");
    Process& first = start_coordinator(kDomain, "coordinator_first");
    start_workers(kDomain, first, 1, 2);
    plan.out = path("dds");
    plan.request_id = "restart-me";
    Process& watch = start_watch(kDomain, "watch", plan.request_id);
    Process& client = start("plan", distributed_plan_command(kDomain, plan));
    ASSERT_TRUE(wait_until([&] { return progress_evaluations(watch) >= 6000; }, seconds(60)));
    first.kill_now();
    const std::uint64_t killed_at = progress_evaluations(watch);
    const auto restart = Clock::now();
    Process& second = start_coordinator(kDomain, "coordinator_second");
    double taken = 0;
    ASSERT_EQ(finish(client, &taken), std::optional<int>(0)) << tail(client.err());
    expect_same_files("reference", "dds");
    const std::regex resumed(
        "request 'restart-me' resumed from its checkpoint at iteration "
        "([0-9]+) \\(([0-9]+) evaluations\\)");
    std::smatch match;
    const std::string log = second.err();
    ASSERT_TRUE(std::regex_search(log, match, resumed)) << tail(log);
    const std::uint64_t resumed_evaluations = std::stoull(match[2].str());
    // The checkpoint of the last completed iteration: at most one GA iteration (38) behind what
    // the watch had seen (progress, at most every 0.05 s, is written before the checkpoint), and
    // before the end.
    EXPECT_GT(std::stoull(match[1].str()), 0u);
    EXPECT_GE(resumed_evaluations + 38, killed_at);
    EXPECT_LT(resumed_evaluations,
              read_json(plan.out + "/result.json")["evaluations"].get<std::uint64_t>());
    std::printf(
        "[timing] coordinator killed at %llu evaluations, resumed at %llu; finished %.2f s "
        "after the restart\n",
        static_cast<unsigned long long>(killed_at),
        static_cast<unsigned long long>(resumed_evaluations), since(restart));
}

}  // namespace
}  // namespace trajswarm::coordinator::test
