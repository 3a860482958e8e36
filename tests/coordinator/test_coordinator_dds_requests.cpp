// Requests to the coordinator, as processes of the real `trajswarm` binary and a raw DDS client:
// malformed requests are rejected with a reason and the next is served, a cancel stops only its
// request, two concurrent clients each get their own result.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "coordinator_dds_fixture.hpp"
#include "coordinator_test_support.hpp"
#include "protocol/plan_request.hpp"
#include "protocol/wire.hpp"
#include "request_samples.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace trajswarm::coordinator::test {
namespace {

using Requests = CoordinatorDds;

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

// The requests of these cases: seed 4, 1500 evaluations.
PlanRequestData valid_request(const std::string& id, const std::string& client) {
    return two_obstacles_request(id, client, 4, 1500);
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
