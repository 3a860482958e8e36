// The coordinator's request validation: every kind of malformed request gets an Error naming the
// problem, never a crash; and the wire's conventions mapped to RunRequest's. The checkpoint files
// of the requests: test_checkpoint_files.cpp.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "protocol/request_validation.hpp"
#include "request_samples.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"

using namespace trajswarm;
using namespace trajswarm::coordinator;
using trajswarm::coordinator::test::replaced;
using trajswarm::coordinator::test::valid_request;

namespace {

// The rejection reason, or "" if the request is accepted.
std::string reason(const PlanRequestData& request, const RequestLimits& limits = {}) {
    try {
        validate_request(request, limits);
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

struct Case {
    const char* name;
    std::function<void(PlanRequestData&)> spoil;
    const char* expected;  // a part of the reason
};

TEST(RequestValidation, ValidRequestGivesTheSessionThePlannerWouldRun) {
    const PlanRequestData request = valid_request();
    const ValidatedRequest v = validate_request(request, {});
    EXPECT_EQ(v.model->dimension(), 33);
    EXPECT_EQ(v.spec.bounds.lower.size(), 33u);
    EXPECT_EQ(v.spec.initial_guess.size(), 33u);
    EXPECT_EQ(v.spec.budget.max_evaluations, 400u);
    EXPECT_EQ(v.spec.seed, 5u);
    EXPECT_EQ(v.session->pending().size(), 40u);  // GA population
    EXPECT_EQ(v.session->pending().front().x, v.spec.initial_guess);

    PlanRequestData defaults = request;
    defaults.max_evaluations = 0;  // "use the default"
    defaults.target_cost = -1;     // no target
    const Budget budget = request_budget(defaults, {});
    EXPECT_EQ(budget.max_evaluations, kDefaultPlanEvaluations);
    EXPECT_EQ(budget.target_cost, -std::numeric_limits<double>::infinity());
    defaults.target_cost = 2.5;
    EXPECT_EQ(request_budget(defaults, {}).target_cost, 2.5);
}

// A request's torque limits reach the cost model (issue 19): enforced, they are the robot's, and
// the cost is the one of the same scenario read from its files with those limits, bit for bit.
TEST(RequestValidation, TorqueLimitsOfTheRequestAreTheCostModels) {
    const std::vector<double> tight = {150, 1630, 570, 110, 120, 10};  // joint 1 slows the path
    PlanRequestData request = valid_request();
    request.scenario_yaml += "enforce_torque_limits: true\n";
    request.torque_limits = tight;
    const ValidatedRequest v = validate_request(request, {});
    ASSERT_TRUE(v.model->scenario().enforce_torque_limits);
    for (int j = 0; j < 6; ++j)
        EXPECT_EQ(v.model->robot().limits()[j].torque, tight[j]) << "joint " << j + 1;

    ScenarioSources sources =
        read_scenario_sources(std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/two_obstacles.yaml");
    sources.yaml += "enforce_torque_limits: true\n";
    sources.torque_limits = tight;
    const CostModel local(build_scenario(sources));
    CostWorkspace remote_workspace(*v.model), local_workspace(local);
    const CostBreakdown remote = evaluate(*v.model, v.spec.initial_guess.data(), remote_workspace);
    const CostBreakdown here = evaluate(local, v.spec.initial_guess.data(), local_workspace);
    EXPECT_EQ(remote.total, here.total);
    EXPECT_GT(remote.torque_time_scale, 1.0);  // the limits took part: the path was slowed

    // The shipped limits file's torque limits (joint 1 at 970 N m) slow it less.
    request.torque_limits = valid_request().torque_limits;
    const ValidatedRequest shipped = validate_request(request, {});
    CostWorkspace shipped_workspace(*shipped.model);
    const CostBreakdown loose =
        evaluate(*shipped.model, shipped.spec.initial_guess.data(), shipped_workspace);
    EXPECT_LT(loose.torque_time_scale, remote.torque_time_scale);
    std::printf(
        "initial guess: cost %.17g with joint 1 at 150 N m (torque time scale %.6f), "
        "%.17g at 970 N m (%.6f)\n",
        remote.total, remote.torque_time_scale, loose.total, loose.torque_time_scale);
}

// Deep or bloated documents are refused before tinyxml or yaml-cpp recurse into them (a URDF
// nested 100,000 deep overflowed the coordinator's stack), with the limit named; the shipped
// scenario passes the same checks.
TEST(RequestValidation, DeepDocumentsAreRefusedBeforeAnyParser) {
    std::string deep_urdf = "<?xml version=\"1.0\"?><robot name=\"deep\">";
    for (int i = 0; i < 100000; ++i)
        deep_urdf += "<a>";
    for (int i = 0; i < 100000; ++i)
        deep_urdf += "</a>";
    deep_urdf += "</robot>";
    PlanRequestData request = valid_request();
    request.robot_urdf = deep_urdf;
    EXPECT_EQ(reason(request), "robot URDF: XML elements nested more than 64 deep");

    request = valid_request();
    request.scenario_yaml += "\nextra: " + std::string(50000, '[') + std::string(50000, ']') + "\n";
    EXPECT_EQ(reason(request), "scenario YAML: YAML flow collections nested more than 64 deep");

    request = valid_request();
    std::string nested = "\nextra:\n";
    for (int i = 1; i <= 100; ++i)
        nested += std::string(static_cast<std::size_t>(i), ' ') + "k" + std::to_string(i) + ":\n";
    request.scenario_yaml += nested;
    EXPECT_EQ(reason(request), "scenario YAML: YAML blocks nested more than 64 deep");

    request = valid_request();
    std::string flat = "<?xml version=\"1.0\"?><robot name=\"flat\">";
    for (int i = 0; i < 100001; ++i)
        flat += "<a/>";
    request.robot_urdf = flat + "</robot>";
    EXPECT_EQ(reason(request), "robot URDF: more than 100000 XML elements");

    request = valid_request();
    request.robot_urdf = "<robot name=\"x\"><link name=\"a";
    EXPECT_EQ(reason(request), "robot URDF: unterminated element tag");

    // Comments, declarations and quoted '>' do not count as nesting.
    request = valid_request();
    request.robot_urdf =
        replaced(request.robot_urdf, "<robot", "<!-- <a><a><a> --><!DOCTYPE robot><robot");
    EXPECT_EQ(reason(request), "");
}

// A request that would cost the service too much is refused with a quota reason.
TEST(RequestValidation, QuotasOnWorkCheckpointAndHistory) {
    PlanRequestData request = valid_request();
    request.parameter_names = {"population"};
    request.parameter_values = {4096};
    request.max_evaluations = 40960;
    RequestLimits limits;
    EXPECT_EQ(reason(request, limits), "");  // 4096 x 33 x 64 = 8.6 million
    limits.max_work_per_iteration = 1'000'000;
    EXPECT_EQ(reason(request, limits)
                  .rfind("quota: work per iteration 8650752 (population 4096 "
                         "x dimension 33 x samples 64)",
                         0),
              0u)
        << reason(request, limits);
    limits = RequestLimits();
    limits.max_checkpoint_bytes = 1'000'000;
    EXPECT_EQ(reason(request, limits).rfind("quota: checkpoint of about 4325376 bytes", 0), 0u)
        << reason(request, limits);
    limits = RequestLimits();
    request.parameter_values = {8};
    request.max_evaluations = 8'000'016;
    EXPECT_EQ(reason(request, limits)
                  .rfind("quota: 8000016 evaluations at population 8 would "
                         "record more than 1000000 iterations",
                         0),
              0u)
        << reason(request, limits);
}

TEST(RequestValidation, EveryMalformedRequestIsRejectedWithAReason) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<Case> cases = {
        {"NaN in the scenario",
         [](auto& r) {
             r.scenario_yaml = replaced(r.scenario_yaml, "[1.2, 0.0, 0.7]", "[.nan, 0, 0.7]");
         },
         "vias[0].position"},
        {"inf in the scenario",
         [](auto& r) {
             r.scenario_yaml = replaced(r.scenario_yaml, "[1.2, 0.0, 0.7]", "[1.2, .inf, 0.7]");
         },
         "vias[0].position"},
        {"wrong vector length",
         [](auto& r) {
             r.scenario_yaml =
                 replaced(r.scenario_yaml, "joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
                          "joints: [-0.66, -0.65, 0.35, 0.0, 0.30]");
         },
         "start.joints"},
        {"wrong acceleration limit count",
         [](auto& r) {
             r.acceleration_limits = {1, 2, 3};
         },
         "acceleration limits"},
        {"NaN acceleration limit", [nan](auto& r) { r.acceleration_limits[2] = nan; },
         "acceleration limits"},
        {"wrong torque limit count",
         [](auto& r) {
             r.torque_limits = {970, 1630, 570};
         },
         "torque_limits: expected 6 values (N m, one per joint), got 3"},
        {"NaN torque limit", [nan](auto& r) { r.torque_limits[2] = nan; },
         "torque_limits: value 3 for joint"},
        {"negative torque limit", [](auto& r) { r.torque_limits[3] = -110; },
         "torque_limits: value 4 for joint"},
        {"zero torque limit", [](auto& r) { r.torque_limits[0] = 0; },
         "torque_limits: value 1 for joint"},
        {"torque limits enforced but none",
         [](auto& r) {
             r.scenario_yaml += "enforce_torque_limits: true\n";
             r.torque_limits.clear();  // and the shipped URDF's efforts are 0
         },
         "enforce_torque_limits: the robot has no torque limit on every joint"},
        {"unreachable goal",
         [](auto& r) {
             r.scenario_yaml = replaced(r.scenario_yaml, "position: [0.9, 0.7, 0.4]",
                                        "position: [3.5, 0.7, 0.4]");
         },
         "goal"},
        {"start in collision",
         [](auto& r) {
             r.scenario_yaml +=
                 "  - name: boulder\n    shape: sphere\n    position: [0.9, -0.7, 0.4]\n"
                 "    radius: 0.2\n";
         },
         "boulder"},
        {"empty URDF", [](auto& r) { r.robot_urdf.clear(); }, "robot.urdf"},
        // Refused by the pre-parse document checks (document_limits.hpp) before urdfdom.
        {"broken URDF", [](auto& r) { r.robot_urdf = "<robot name='kr15'><link name="; },
         "robot URDF: unterminated element tag"},
        {"YAML syntax error", [](auto& r) { r.scenario_yaml = "name: [unclosed\n"; }, "scenario"},
        {"deeply nested YAML",
         [](auto& r) { r.scenario_yaml = std::string(100000, '[') + std::string(100000, ']'); },
         "scenario YAML: YAML flow collections nested more than 64 deep"},
        {"unknown algorithm", [](auto& r) { r.algorithm = "nelder-mead"; }, "nelder-mead"},
        {"zero population",
         [](auto& r) {
             r.parameter_names = {"population"};
             r.parameter_values = {0};
         },
         "population"},
        {"NaN parameter",
         [nan](auto& r) {
             r.parameter_names = {"mutation_probability"};
             r.parameter_values = {nan};
         },
         "mutation_probability"},
        {"unknown parameter",
         [](auto& r) {
             r.parameter_names = {"temperature"};
             r.parameter_values = {1};
         },
         "temperature"},
        {"parameter lists of different lengths",
         [](auto& r) {
             r.parameter_names = {"population", "elites"};
             r.parameter_values = {20};
         },
         "2 names but 1 values"},
        {"parameter given twice",
         [](auto& r) {
             r.parameter_names = {"elites", "elites"};
             r.parameter_values = {1, 2};
         },
         "twice"},
        {"population above the cap",
         [](auto& r) {
             r.parameter_names = {"population"};
             r.parameter_values = {5000};
         },
         "population cap of 4096"},
        {"swarm above the cap",
         [](auto& r) {
             r.algorithm = "pso";
             r.parameter_names = {"swarm_size"};
             r.parameter_values = {1e6};
         },
         "swarm_size"},
        {"negative wall time", [](auto& r) { r.max_wall_seconds = -1; }, "max_wall_seconds"},
        {"NaN wall time", [nan](auto& r) { r.max_wall_seconds = nan; }, "max_wall_seconds"},
        {"NaN target", [nan](auto& r) { r.target_cost = nan; }, "target_cost"},
        {"absurd evaluation count", [](auto& r) { r.max_evaluations = 1ULL << 62; }, "absurd"},
        {"budget below the first batch", [](auto& r) { r.max_evaluations = 10; }, "first batch"},
        {"oversize scenario",
         [](auto& r) { r.scenario_yaml += "#" + std::string(1 << 20, 'x') + "\n"; }, "oversize"},
        {"empty request id", [](auto& r) { r.request_id.clear(); }, "empty request id"},
        {"overlong request id", [](auto& r) { r.request_id = std::string(256, 'r'); }, "256"},
    };
    for (const Case& c : cases) {
        PlanRequestData request = valid_request();
        c.spoil(request);
        const std::string why = reason(request);
        EXPECT_NE(why, "") << c.name << " was accepted";
        if (std::getenv("SHOW_REASONS"))
            std::printf("%s: %s\n", c.name, why.c_str());
        EXPECT_NE(why.find(c.expected), std::string::npos) << c.name << ": " << why;
    }
    // The valid request itself passes, and so does a YAML that only grows within the limit.
    EXPECT_EQ(reason(valid_request()), "");
    RequestLimits small;
    small.max_request_bytes = 1000;
    EXPECT_NE(reason(valid_request(), small).find("oversize"), std::string::npos);
    small.max_request_bytes = 1 << 20;
    small.max_population = 39;
    EXPECT_NE(reason(valid_request(), small).find("cap of 39"), std::string::npos);
}

// Issue 20 item 6: the wire's conventions (0 = default evaluations, target <= 0 = none) become
// RunRequest's (Budget: -inf = no target) in one place, and back.
TEST(RunRequestConversion, WireConventionsMapToTheBudgetsAndBack) {
    PlanRequestData wire;
    wire.algorithm = "pso";
    wire.seed = 9;
    wire.parameter_names = {"swarm_size", "topology"};
    wire.parameter_values = {12, 1};
    wire.max_evaluations = 0;
    wire.target_cost = 0.0;
    RunRequest run = run_request(wire);
    EXPECT_EQ(run.algorithm, "pso");
    EXPECT_EQ(run.seed, 9u);
    EXPECT_EQ(run.parameters, (AlgorithmParameters{{"swarm_size", 12}, {"topology", 1}}));
    EXPECT_EQ(run.budget.max_evaluations, kDefaultPlanEvaluations);
    EXPECT_EQ(run.budget.target_cost, -std::numeric_limits<double>::infinity());
    wire.target_cost = -3.0;  // an old client's "no target" too
    EXPECT_EQ(run_request(wire).budget.target_cost, -std::numeric_limits<double>::infinity());
    wire.target_cost = 2.5;
    EXPECT_EQ(run_request(wire).budget.target_cost, 2.5);

    run.budget.max_evaluations = 700;
    run.budget.stall_iterations = 4;
    run.budget.target_cost = -std::numeric_limits<double>::infinity();
    PlanRequestData sent;
    set_run_request(sent, run);
    EXPECT_EQ(sent.algorithm, "pso");
    EXPECT_EQ(sent.seed, 9u);
    EXPECT_EQ(sent.parameter_names, (std::vector<std::string>{"swarm_size", "topology"}));
    EXPECT_EQ(sent.parameter_values, (std::vector<double>{12, 1}));
    EXPECT_EQ(sent.max_evaluations, 700u);
    EXPECT_EQ(sent.stall_iterations, 4u);
    EXPECT_EQ(sent.target_cost, 0.0);  // what old coordinators read as "no target"
    const RunRequest back = run_request(sent);
    EXPECT_EQ(back.budget.max_evaluations, 700u);
    EXPECT_EQ(back.budget.stall_iterations, 4u);
    EXPECT_EQ(back.budget.target_cost, -std::numeric_limits<double>::infinity());
    sent.parameter_names.push_back("c1");
    EXPECT_THROW(run_request(sent), Error);  // names and values differ in length
}

}  // namespace
