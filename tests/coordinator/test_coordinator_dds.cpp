// The distributed planner end to end, as processes of the real `trajswarm` binary: coordinator,
// workers, plan/watch/cancel clients on a loopback-only DDS domain (one per test case, 220-226).
// The reference for every result is `trajswarm plan --in-process` with the same arguments: the
// distributed result.json (timings and thread count aside), history.csv and trajectory.csv must be
// identical to it, byte for byte.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <thread>

#include "coordinator_test_support.hpp"
#include "protocol/plan_request.hpp"
#include "protocol/wire.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace trajswarm::coordinator::test {
namespace {

using std::chrono::seconds;
using Json = nlohmann::json;

double since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

class CoordinatorDds : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        scratch_ = std::make_unique<ScratchDirectory>(std::string(info->name()));
        clean_shared_memory();
    }

    void TearDown() override {
        if (HasFailure()) {
            for (const auto& p : processes_) {
                std::printf("---- %s (stderr, last lines)\n%s", p->name().c_str(),
                            tail(p->err(), 30).c_str());
            }
        }
        processes_.clear();  // SIGKILL and reap whatever still runs
        clean_shared_memory(domains_);
        // Killed participants leave port segments that `fastdds shm clean` does not see.
        for (int domain : domains_) {
            const std::vector<std::string> left = shared_memory_files(domain);
            EXPECT_TRUE(left.empty()) << left.size() << " shared-memory file(s) of domain "
                                      << domain << " left, e.g. " << left.front();
        }
        scratch_.reset();
    }

    std::string path(const std::string& name) const { return *scratch_ / name; }

    Process& start(const std::string& name, const std::vector<std::string>& argv) {
        processes_.push_back(std::make_unique<Process>(argv, path(name)));
        return *processes_.back();
    }

    Process& start_coordinator(int domain, const std::string& name = "coordinator") {
        domains_.insert(domain);
        Process& p = start(name, coordinator_command(domain, path("state")));
        return p;
    }

    // Starts `count` workers named w<first>..; waits until the coordinator knows them all.
    void start_workers(int domain, Process& coordinator, int first, int count, int threads = 1) {
        for (int i = first; i < first + count; ++i) {
            workers_[i] = &start("worker" + std::to_string(i),
                                 worker_command(domain, threads, "w" + std::to_string(i)));
        }
        for (int i = first; i < first + count; ++i) {
            const std::string joined = "worker 'w" + std::to_string(i) + "' joined";
            ASSERT_TRUE(wait_until(
                [&] { return coordinator.err().find(joined) != std::string::npos; }, seconds(20)))
                << "the coordinator did not see w" << i;
        }
    }

    // The in-process reference run of `plan`, into <scratch>/<name>.
    Json reference(PlanArguments plan, const std::string& name) {
        plan.out = path(name);
        Process& p = start(name + "_plan", in_process_plan_command(plan));
        const auto code = p.wait(seconds(90));
        EXPECT_EQ(code, std::optional<int>(0)) << tail(p.err());
        return comparable_result(plan.out);
    }

    // Every file of a distributed run equals the reference's.
    void expect_same_files(const std::string& reference_name, const std::string& run_name) {
        const Json ref = comparable_result(path(reference_name));
        const Json run = comparable_result(path(run_name));
        ASSERT_TRUE(ref.is_object()) << reference_name;
        ASSERT_TRUE(run.is_object()) << run_name << " has no result.json";
        EXPECT_EQ(run, ref) << run_name;
        EXPECT_EQ(run["cost"], ref["cost"]);
        EXPECT_EQ(run["x"], ref["x"]);
        EXPECT_TRUE(run["feasible"].get<bool>()) << run_name;
        for (const char* file : {"/history.csv", "/trajectory.csv"}) {
            const std::string a = read_file(path(reference_name) + file);
            EXPECT_FALSE(a.empty()) << reference_name << file;
            EXPECT_TRUE(a == read_file(path(run_name) + file)) << run_name << file << " differs";
        }
    }

    // A watch of `request_id`, started before the request so that it misses nothing: returns
    // once it has matched the coordinator's writers.
    Process& start_watch(int domain, const std::string& name, const std::string& request_id) {
        Process& watch = start(name, watch_command(domain, request_id));
        EXPECT_TRUE(wait_until(
            [&] { return watch.err().find("watch: following") != std::string::npos; }, seconds(20)))
            << name << " did not match the coordinator";
        return watch;
    }

    // Latest evaluation count seen in a watch's progress lines.
    static std::uint64_t progress_evaluations(const Process& watch) {
        std::uint64_t evaluations = 0;
        for (const Json& line : json_lines(watch.out())) {
            if (line.value("type", "") == "progress")
                evaluations = line["evaluations"].get<std::uint64_t>();
        }
        return evaluations;
    }

    std::unique_ptr<ScratchDirectory> scratch_;
    std::vector<std::unique_ptr<Process>> processes_;
    std::set<int> domains_;  // of the coordinators started: cleaned of shared memory at the end
    std::map<int, Process*> workers_;
};

PlanArguments plan_arguments(const std::string& algorithm, std::uint64_t seed,
                             std::uint64_t evaluations) {
    PlanArguments p;
    p.algorithm = algorithm;
    p.seed = seed;
    p.max_evaluations = evaluations;
    return p;
}

// Runs a distributed plan to its end; returns the exit code (nullopt: did not end in time).
std::optional<int> finish(Process& plan, double* seconds_taken = nullptr) {
    const auto start = Clock::now();
    const auto code = plan.wait(seconds(100));
    if (seconds_taken)
        *seconds_taken = since(start);
    return code;
}

using EndToEnd = CoordinatorDds;
using Faults = CoordinatorDds;
using Requests = CoordinatorDds;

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

// A request straight onto the wire (the CLI cannot produce most of these).
class RawClient {
  public:
    explicit RawClient(int domain) {
        dds::DdsSettings settings;
        settings.domain = domain;
        settings.profile_path = std::string(TRAJSWARM_DEPLOY_DIR) + "/dds/loopback.xml";
        participant_ = dds::make_participant(settings, "raw-client");
        statuses_ = std::make_unique<dds::Reader<trajswarm_idl::PlanStatus>>(participant_);
        requests_ = std::make_unique<dds::Writer<trajswarm_idl::PlanRequest>>(participant_);
    }

    void submit(const PlanRequestData& request) { requests_->write(to_wire(request)); }

    // Collects statuses until `done` holds for the collected map (request id -> statuses).
    bool collect(const std::function<bool()>& done, milliseconds timeout) {
        const auto deadline = Clock::now() + timeout;
        while (Clock::now() < deadline) {
            if (auto s = statuses_->take(milliseconds(50)))
                seen[s->request_id()].push_back(*s);
            if (done())
                return true;
        }
        return done();
    }

    // The last status of `id` answering `client` (a rejected duplicate shares the instance).
    const trajswarm_idl::PlanStatus* last(const std::string& id, const std::string& client) const {
        const auto it = seen.find(id);
        if (it == seen.end())
            return nullptr;
        for (auto s = it->second.rbegin(); s != it->second.rend(); ++s)
            if (s->client_id() == client)
                return &*s;
        return nullptr;
    }

    bool terminal(const std::string& id, const std::string& client) const {
        const auto* s = last(id, client);
        return s != nullptr && is_terminal(s->state());
    }

    std::map<std::string, std::vector<trajswarm_idl::PlanStatus>> seen;

  private:
    dds::ParticipantHandle participant_;
    std::unique_ptr<dds::Reader<trajswarm_idl::PlanStatus>> statuses_;
    std::unique_ptr<dds::Writer<trajswarm_idl::PlanRequest>> requests_;
};

PlanRequestData valid_request(const std::string& id, const std::string& client) {
    const ScenarioSources sources = read_scenario_sources(scenario_path("two_obstacles"));
    PlanRequestData r;
    r.request_id = id;
    r.client_id = client;
    r.scenario_yaml = sources.yaml;
    r.robot_urdf = sources.urdf_xml;
    r.acceleration_limits = sources.acceleration_limits;
    r.torque_limits = sources.torque_limits;
    r.algorithm = "ga";
    r.seed = 4;
    r.max_evaluations = 1500;
    return r;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos)
        text.replace(at, from.size(), to);
    return text;
}

TEST_F(Requests, MalformedRequestsAreRejectedAndTheNextIsServed) {
    constexpr int kDomain = 224;
    Process& coordinator = start_coordinator(kDomain);
    start_workers(kDomain, coordinator, 1, 1);
    RawClient client(kDomain);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    struct Bad {
        std::string id;
        std::function<void(PlanRequestData&)> spoil;
        std::string expected;  // part of the reason
    };
    const std::vector<Bad> cases = {
        {"nan",
         [](auto& r) {
             r.scenario_yaml = replaced(r.scenario_yaml, "[1.2, 0.0, 0.7]", "[.nan, 0, 0.7]");
         },
         "NaN or infinity"},
        {"inf",
         [](auto& r) {
             r.scenario_yaml = replaced(r.scenario_yaml, "[1.2, 0.0, 0.7]", "[1.2, .inf, 0.7]");
         },
         "NaN or infinity"},
        {"vector-length",
         [](auto& r) {
             r.scenario_yaml = replaced(r.scenario_yaml, "[-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
                                        "[-0.66, -0.65, 0.35, 0.0, 0.30]");
         },
         "start.joints"},
        {"limits-length", [](auto& r) { r.acceleration_limits.resize(4); }, "expected 6 values"},
        {"torque-limits-length", [](auto& r) { r.torque_limits.resize(4); },
         "torque_limits: expected 6 values (N m, one per joint), got 4"},
        {"unknown-algorithm", [](auto& r) { r.algorithm = "simplex"; },
         "unknown optimization algorithm"},
        {"zero-population",
         [](auto& r) {
             r.parameter_names = {"population"};
             r.parameter_values = {0};
         },
         "'population'"},
        {"nan-parameter",
         [nan](auto& r) {
             r.parameter_names = {"mutation_sigma"};
             r.parameter_values = {nan};
         },
         "must be finite"},
        {"parameter-lists",
         [](auto& r) {
             r.parameter_names = {"population", "elites"};
             r.parameter_values = {10};
         },
         "2 names but 1 values"},
        {"negative-budget", [](auto& r) { r.max_wall_seconds = -5; }, "max_wall_seconds"},
        {"inf-target", [inf](auto& r) { r.target_cost = inf; }, "target_cost"},
        {"unreachable-goal",
         [](auto& r) {
             r.scenario_yaml = replaced(r.scenario_yaml, "[0.9, 0.7, 0.4]", "[3.0, 0.7, 0.4]");
         },
         "goal is unreachable"},
        {"start-in-collision",
         [](auto& r) {
             r.scenario_yaml +=
                 "  - name: boulder\n    shape: sphere\n    position: [0.9, -0.7, "
                 "0.4]\n    radius: 0.2\n";
         },
         "at the start configuration"},
        {"empty-urdf", [](auto& r) { r.robot_urdf.clear(); }, "no URDF content"},
        {"broken-urdf", [](auto& r) { r.robot_urdf = "<robot name=\"kr15\"><link name="; }, "URDF"},
        {"population-cap",
         [](auto& r) {
             r.parameter_names = {"population"};
             r.parameter_values = {5000};
         },
         "population cap of 4096"},
        // Over the coordinator's 1 MiB for YAML + URDF, each text within its 1 MiB wire bound
        // (a larger one never leaves the writer: Writer refuses it).
        {"oversize",
         [](auto& r) {
             r.scenario_yaml += "#" + std::string(1000000, 'x') + "\n";
             r.robot_urdf += "<!--" + std::string(60000, 'x') + "-->\n";
         },
         "oversize scenario"},
        {"", [](auto&) {}, "empty request id"},
    };
    for (const Bad& c : cases) {
        PlanRequestData r = valid_request(c.id, "client-bad-" + c.id);
        c.spoil(r);
        client.submit(r);
    }
    // A valid request, and then the same id with other content from another client.
    client.submit(valid_request("dup", "client-a"));
    ASSERT_TRUE(client.collect(
        [&] {
            const auto* s = client.last("dup", "client-a");
            return s != nullptr && s->state() == trajswarm_idl::RUNNING;
        },
        seconds(30)));
    PlanRequestData duplicate = valid_request("dup", "client-b");
    duplicate.seed = 99;
    client.submit(duplicate);

    auto all_answered = [&] {
        for (const Bad& c : cases)
            if (!client.terminal(c.id, "client-bad-" + c.id))
                return false;
        return client.terminal("dup", "client-b") && client.terminal("dup", "client-a");
    };
    ASSERT_TRUE(client.collect(all_answered, seconds(60))) << tail(coordinator.err());
    for (const Bad& c : cases) {
        const auto* s = client.last(c.id, "client-bad-" + c.id);
        ASSERT_NE(s, nullptr) << c.id;
        EXPECT_EQ(s->state(), trajswarm_idl::REJECTED) << c.id;
        EXPECT_NE(s->reason().find(c.expected), std::string::npos)
            << "'" << c.id << "': " << s->reason();
    }
    const auto* rejected = client.last("dup", "client-b");
    EXPECT_EQ(rejected->state(), trajswarm_idl::REJECTED);
    EXPECT_NE(rejected->reason().find("duplicate request id"), std::string::npos);
    const auto* original = client.last("dup", "client-a");
    EXPECT_EQ(original->state(), trajswarm_idl::SUCCEEDED) << original->reason();
    EXPECT_EQ(original->evaluations(), 1484u);  // 40 + 38 x 38 (GA): undisturbed, full budget

    // And the coordinator serves the next valid request.
    client.submit(valid_request("next", "client-c"));
    ASSERT_TRUE(client.collect([&] { return client.terminal("next", "client-c"); }, seconds(60)));
    EXPECT_EQ(client.last("next", "client-c")->state(), trajswarm_idl::SUCCEEDED);
    EXPECT_TRUE(coordinator.running());
    std::printf("%zu kinds of malformed request rejected, plus a duplicate id\n", cases.size());
}

TEST_F(Requests, CancelStopsOneRequestAndTheOtherContinues) {
    constexpr int kDomain = 225;
    PlanArguments keep = plan_arguments("sa", 21, 3000);
    reference(keep, "reference");
    Process& coordinator = start_coordinator(kDomain);
    start_workers(kDomain, coordinator, 1, 2);
    PlanArguments endless = plan_arguments("ga", 22, 1000000);
    endless.out = path("cancelled");
    endless.request_id = "cancel-me";
    keep.out = path("kept");
    keep.request_id = "keep-going";
    Process& watch = start_watch(kDomain, "watch", endless.request_id);
    Process& doomed = start("plan_cancelled", distributed_plan_command(kDomain, endless));
    Process& kept = start("plan_kept", distributed_plan_command(kDomain, keep));
    ASSERT_TRUE(wait_until([&] { return progress_evaluations(watch) >= 600; }, seconds(60)));
    const auto cancel_start = Clock::now();
    Process& cancel = start("cancel", cancel_command(kDomain, endless.request_id));
    ASSERT_EQ(cancel.wait(seconds(20)), std::optional<int>(0)) << tail(cancel.err());
    const double cancel_seconds = since(cancel_start);
    const Json answer = json_lines(cancel.out()).at(0);
    EXPECT_EQ(answer["state"], "CANCELLED");
    // Stopped early: the best so far is written all the same (exit 4, docs/cli.md).
    EXPECT_EQ(doomed.wait(seconds(20)), std::optional<int>(4)) << tail(doomed.err());
    ASSERT_EQ(watch.wait(seconds(20)), std::optional<int>(1));
    EXPECT_EQ(read_json(endless.out + "/result.json")["stop_reason"], "cancelled");

    // It stopped at the iteration where the cancel arrived, without telling a partial one.
    const std::regex cancelled(
        "request 'cancel-me' cancelled by client '[^']*' at iteration "
        "([0-9]+)");
    std::smatch match;
    const std::string log = coordinator.err();
    ASSERT_TRUE(std::regex_search(log, match, cancelled)) << tail(log);
    const std::uint64_t iteration = std::stoull(match[1].str());
    const Json status = json_lines(watch.out()).back();
    EXPECT_EQ(status["state"], "CANCELLED");
    EXPECT_EQ(status["iteration"].get<std::uint64_t>(), iteration);
    EXPECT_EQ(status["evaluations"].get<std::uint64_t>(), 40 + 38 * (iteration - 1));
    std::uint64_t last_progress_iteration = 0;
    for (const Json& line : json_lines(watch.out()))
        if (line.value("type", "") == "progress")
            last_progress_iteration = line["iteration"].get<std::uint64_t>();
    EXPECT_LE(last_progress_iteration, iteration);
    EXPECT_LT(status["evaluations"].get<std::uint64_t>(), 1000000u);

    ASSERT_EQ(finish(kept), std::optional<int>(0)) << tail(kept.err());
    expect_same_files("reference", "kept");
    std::printf("[timing] cancel command took %.2f s; the request stopped at iteration %llu\n",
                cancel_seconds, static_cast<unsigned long long>(iteration));
}

TEST_F(Requests, TwoConcurrentClientsEachGetTheirOwnResult) {
    constexpr int kDomain = 226;
    PlanArguments a = plan_arguments("ga", 31, 20000);
    PlanArguments b = plan_arguments("pso", 32, 20000);
    reference(a, "reference_a");
    reference(b, "reference_b");
    Process& coordinator = start_coordinator(kDomain);
    start_workers(kDomain, coordinator, 1, 2);
    a.out = path("dds_a");
    b.out = path("dds_b");
    a.request_id = "concurrent-a";
    b.request_id = "concurrent-b";
    const auto t0 = Clock::now();
    Process& client_a = start("plan_a", distributed_plan_command(kDomain, a));
    Process& client_b = start("plan_b", distributed_plan_command(kDomain, b));
    double taken_a = 0, taken_b = 0;
    ASSERT_EQ(finish(client_a, &taken_a), std::optional<int>(0)) << tail(client_a.err());
    ASSERT_EQ(finish(client_b, &taken_b), std::optional<int>(0)) << tail(client_b.err());
    expect_same_files("reference_a", "dds_a");
    expect_same_files("reference_b", "dds_b");
    // They ran at the same time: both were accepted before either finished (20,000 evaluations
    // each: at 6,000 the first could finish before the second client was even discovered).
    const std::string log = coordinator.err();
    const std::size_t accepted_a = log.find("request 'concurrent-a' of client");
    const std::size_t accepted_b = log.find("request 'concurrent-b' of client");
    const std::size_t first_done = std::min(log.find("request 'concurrent-a' SUCCEEDED"),
                                            log.find("request 'concurrent-b' SUCCEEDED"));
    ASSERT_NE(first_done, std::string::npos) << tail(log);
    EXPECT_LT(accepted_a, first_done);
    EXPECT_LT(accepted_b, first_done);
    std::printf(
        "[timing] two concurrent requests of 20000 evaluations on 2 workers: both done "
        "after %.2f s\n",
        since(t0));
}

}  // namespace
}  // namespace trajswarm::coordinator::test
