#pragma once
// The fixture of the multi-process coordinator tests (test_coordinator_dds_*.cpp, one executable):
// each case starts a coordinator, workers and clients of the real `trajswarm` binary on its own
// loopback-only DDS domain, in a scratch directory; their stderr is shown when a case fails, and
// the domain's shared memory must be gone at the end.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coordinator_test_support.hpp"

namespace trajswarm::coordinator::test {

using std::chrono::seconds;
using Json = nlohmann::json;

inline double since(Clock::time_point start) {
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

inline PlanArguments plan_arguments(const std::string& algorithm, std::uint64_t seed,
                                    std::uint64_t evaluations) {
    PlanArguments p;
    p.algorithm = algorithm;
    p.seed = seed;
    p.max_evaluations = evaluations;
    return p;
}

// Runs a distributed plan to its end; returns the exit code (nullopt: did not end in time).
inline std::optional<int> finish(Process& plan, double* seconds_taken = nullptr) {
    const auto start = Clock::now();
    const auto code = plan.wait(seconds(100));
    if (seconds_taken)
        *seconds_taken = since(start);
    return code;
}

}  // namespace trajswarm::coordinator::test
