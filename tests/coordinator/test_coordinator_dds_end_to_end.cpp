// The distributed planner end to end, as processes of the real `trajswarm` binary: coordinator,
// workers, plan/watch clients on a loopback-only DDS domain (one per test case). The reference for
// every result is `trajswarm plan --in-process` with the same arguments: the distributed
// result.json (timings and thread count aside), history.csv and trajectory.csv must be identical
// to it, byte for byte.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "coordinator_dds_fixture.hpp"
#include "coordinator_test_support.hpp"

namespace trajswarm::coordinator::test {
namespace {

using EndToEnd = CoordinatorDds;

TEST_F(EndToEnd, OneTwoAndThreeWorkersGiveTheInProcessResult) {
    constexpr int kDomain = 220;
    PlanArguments plan = plan_arguments("ga", 11, 3000);
    auto t0 = Clock::now();
    reference(plan, "reference");
    const double in_process = since(t0);
    Process& coordinator = start_coordinator(kDomain);
    for (int workers = 1; workers <= 3; ++workers) {
        start_workers(kDomain, coordinator, workers, 1);
        const std::string name = "dds_" + std::to_string(workers) + "_workers";
        plan.out = path(name);
        plan.request_id = "e2e-" + std::to_string(workers);
        Process& client = start(name + "_plan", distributed_plan_command(kDomain, plan));
        double taken = 0;
        ASSERT_EQ(finish(client, &taken), std::optional<int>(0)) << tail(client.err());
        expect_same_files("reference", name);
        // Every worker took part (the coordinator logs who answered how many batches).
        const std::regex answered("request '" + plan.request_id + "' answered by ([^\\n]*)");
        std::smatch match;
        const std::string log = coordinator.err();
        ASSERT_TRUE(std::regex_search(log, match, answered)) << tail(log);
        for (int w = 1; w <= workers; ++w) {
            EXPECT_NE(match[1].str().find("w" + std::to_string(w) + "="), std::string::npos)
                << match[1].str();
        }
        const double optimisation =
            read_json(plan.out + "/result.json")["wall_seconds"].get<double>();
        std::printf(
            "[timing] %d worker(s): optimisation %.2f s, client process %.2f s for %llu "
            "evaluations (in process, 1 thread: optimisation %.2f s, process %.2f s); "
            "batches %s\n",
            workers, optimisation, taken, static_cast<unsigned long long>(plan.max_evaluations),
            read_json(path("reference") + "/result.json")["wall_seconds"].get<double>(), in_process,
            match[1].str().c_str());
    }
}

// CMA-ES over DDS on two workers gives the in-process files. lambda 8 and tol_fun 1 make it
// restart within the budget (batches of 8, then 16: checked in the history), so a change of the
// batch size goes through the coordinator too.
TEST_F(EndToEnd, CmaEsWithARestartGivesTheInProcessResult) {
    constexpr int kDomain = 218;
    PlanArguments plan = plan_arguments("cmaes", 1, 3000);  // seed 1 restarts on this cost
    plan.parameters = {"lambda=8", "tol_fun=1"};
    reference(plan, "reference");
    std::set<long> batch_sizes;
    {
        std::ifstream history(path("reference") + "/history.csv");
        std::string line;
        std::getline(history, line);  // header: iteration,evaluations,...
        long previous = 0;
        while (std::getline(history, line)) {
            const long evaluations = std::stol(line.substr(line.find(',') + 1));
            batch_sizes.insert(evaluations - previous);
            previous = evaluations;
        }
    }
    EXPECT_EQ(batch_sizes, (std::set<long>{8, 16}));
    Process& coordinator = start_coordinator(kDomain);
    start_workers(kDomain, coordinator, 2, 1);
    plan.out = path("dds_cmaes");
    plan.request_id = "cmaes-1";
    Process& client = start("dds_cmaes_plan", distributed_plan_command(kDomain, plan));
    ASSERT_EQ(finish(client), std::optional<int>(0)) << tail(client.err());
    expect_same_files("reference", "dds_cmaes");
}

// Mid-run, the only worker dies: the request waits (and says so) with no way to improve, so the
// current best is known exactly. A watch started then must print that best at once (durable
// state, not a live update), then, once a new worker joined, the rest up to the final result.
TEST_F(EndToEnd, WatchStartedMidRunGetsTheCurrentBestThenTheResult) {
    constexpr int kDomain = 221;
    PlanArguments plan = plan_arguments("ga", 3, 20000);
    reference(plan, "reference");
    Process& coordinator = start_coordinator(kDomain);
    start_workers(kDomain, coordinator, 1, 1);
    plan.out = path("dds");
    plan.request_id = "watched";
    Process& early = start_watch(kDomain, "watch_early", plan.request_id);
    const auto early_start = Clock::now();
    Process& client = start("plan", distributed_plan_command(kDomain, plan));
    ASSERT_TRUE(wait_until([&] { return progress_evaluations(early) >= 4000; }, seconds(60)));
    workers_[1]->kill_now();
    ASSERT_TRUE(wait_until(
        [&] {
            return coordinator.err().find("request 'watched' waits for workers") !=
                   std::string::npos;
        },
        seconds(20)));
    std::this_thread::sleep_for(milliseconds(300));  // the early watch has every update now
    Json current_best;
    for (const Json& line : json_lines(early.out()))
        if (line.value("type", "") == "best")
            current_best = line;
    ASSERT_FALSE(current_best.is_null());

    Process& late = start("watch_late", watch_command(kDomain, plan.request_id));
    const auto late_start = Clock::now();
    auto lines_of_late = [&] { return json_lines(late.out()); };
    auto first_of = [&](const std::string& type) -> Json {
        for (const Json& line : lines_of_late())
            if (line.value("type", "") == type)
                return line;
        return Json();
    };
    ASSERT_TRUE(wait_until([&] { return !first_of("best").is_null(); }, seconds(10)));
    const double best_after = since(late_start);
    const Json first_best = first_of("best");
    EXPECT_EQ(first_best["evaluations"], current_best["evaluations"]);
    EXPECT_EQ(first_best["cost"], current_best["cost"]);
    EXPECT_EQ(first_best["decision"], current_best["decision"]);
    // Status and best are separate TRANSIENT_LOCAL topics: a late reader gets them in either
    // order, so wait for the status too.
    ASSERT_TRUE(wait_until([&] { return !first_of("status").is_null(); }, seconds(10)));
    EXPECT_TRUE(first_of("progress").is_null());  // nothing live happened meanwhile
    const Json first_status = first_of("status");
    ASSERT_FALSE(first_status.is_null());
    EXPECT_EQ(first_status["state"], "WAITING_FOR_WORKERS");

    start_workers(kDomain, coordinator, 2, 1);  // the request resumes by itself
    ASSERT_EQ(finish(client), std::optional<int>(0)) << tail(client.err());
    ASSERT_EQ(late.wait(seconds(10)), std::optional<int>(0)) << tail(late.err());
    expect_same_files("reference", "dds");
    const Json result = read_json(plan.out + "/result.json");
    const std::uint64_t final_evaluations = result["evaluations"].get<std::uint64_t>();
    EXPECT_LT(current_best["evaluations"].get<std::uint64_t>(), final_evaluations);
    // Then the final best, then the terminal status with the summary.
    const std::vector<Json> lines = lines_of_late();
    const Json& last = lines.back();
    EXPECT_EQ(last["type"], "status");
    EXPECT_EQ(last["state"], "SUCCEEDED");
    EXPECT_EQ(last["evaluations"].get<std::uint64_t>(), final_evaluations);
    EXPECT_EQ(last["summary"]["decision"], result["x"]);
    // The summary's feasible is the verdict on the exported rows, the one result.json has.
    EXPECT_EQ(last["summary"]["feasible"], result["feasible"]);
    EXPECT_EQ(last["summary"]["exported_duration_s"], result["trajectory"]["exported_duration_s"]);
    Json final_best;
    for (const Json& line : lines)
        if (line.value("type", "") == "best")
            final_best = line;
    EXPECT_EQ(final_best["evaluations"].get<std::uint64_t>(), final_evaluations);
    EXPECT_EQ(final_best["cost"], result["cost"]["total"]);
    EXPECT_EQ(final_best["decision"], result["x"]);
    EXPECT_GT(final_best["samples"].get<std::size_t>(), 10u);  // timed samples came along
    // Progress is written at most every --progress-interval (0.05 s by default), not after each
    // of the hundreds of iterations: the early watch, there from the start, saw at most one
    // report per interval of its lifetime (plus the last iteration's).
    ASSERT_EQ(early.wait(seconds(10)), std::optional<int>(0)) << tail(early.err());
    const double early_seconds = since(early_start);
    std::size_t early_progress = 0;
    for (const Json& line : json_lines(early.out()))
        if (line.value("type", "") == "progress")
            ++early_progress;
    const auto iterations = result["iterations"].get<std::size_t>();
    EXPECT_GE(early_progress, 2u);
    EXPECT_LE(early_progress, static_cast<std::size_t>(early_seconds / 0.05) + 2);
    std::printf("[timing] early watch: %zu progress reports in %.2f s for %zu iterations\n",
                early_progress, early_seconds, iterations);
    std::printf(
        "[timing] late watch: the current best (at %llu of %llu evaluations, while "
        "waiting for workers) after %.2f s; %zu lines until the end\n",
        static_cast<unsigned long long>(first_best["evaluations"].get<std::uint64_t>()),
        static_cast<unsigned long long>(final_evaluations), best_after, lines.size());
}

}  // namespace
}  // namespace trajswarm::coordinator::test
