// The coordinator's request validation (every kind of malformed request gets an Error naming the
// problem, never a crash) and its checkpoint files (round trip, atomic replace, damage detected).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "coordinator/checkpoint.hpp"
#include "protocol/request_validation.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"

using namespace trajswarm;
using namespace trajswarm::coordinator;

namespace {

PlanRequestData valid_request() {
    const ScenarioSources sources =
        read_scenario_sources(std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/two_obstacles.yaml");
    PlanRequestData r;
    r.request_id = "req-1";
    r.client_id = "client-1";
    r.scenario_yaml = sources.yaml;
    r.robot_urdf = sources.urdf_xml;
    r.acceleration_limits = sources.acceleration_limits;
    r.torque_limits = sources.torque_limits;
    r.algorithm = "ga";
    r.seed = 5;
    r.max_evaluations = 400;
    return r;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos)
        text.replace(at, from.size(), to);
    return text;
}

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
        replace(request.robot_urdf, "<robot", "<!-- <a><a><a> --><!DOCTYPE robot><robot");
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
             r.scenario_yaml = replace(r.scenario_yaml, "[1.2, 0.0, 0.7]", "[.nan, 0, 0.7]");
         },
         "vias[0].position"},
        {"inf in the scenario",
         [](auto& r) {
             r.scenario_yaml = replace(r.scenario_yaml, "[1.2, 0.0, 0.7]", "[1.2, .inf, 0.7]");
         },
         "vias[0].position"},
        {"wrong vector length",
         [](auto& r) {
             r.scenario_yaml =
                 replace(r.scenario_yaml, "joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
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
             r.scenario_yaml =
                 replace(r.scenario_yaml, "position: [0.9, 0.7, 0.4]", "position: [3.5, 0.7, 0.4]");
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

// Descriptors this process has open (to see which slot files the store keeps open).
std::size_t open_files() {
    std::size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
        (void)entry;
        ++n;
    }
    return n;
}

class CheckpointFiles : public ::testing::Test {
  protected:
    void SetUp() override {
        directory_ = std::filesystem::temp_directory_path() /
                     ("trajswarm_ckpt_test_" + std::to_string(::getpid()));
        std::filesystem::remove_all(directory_);
    }
    void TearDown() override { std::filesystem::remove_all(directory_); }
    std::filesystem::path directory_;
};

TEST_F(CheckpointFiles, RoundTripReplaceAndDamage) {
    const CheckpointStore store((directory_ / "nested" / "state").string());
    EXPECT_TRUE(std::filesystem::is_directory(store.directory()));

    Checkpoint a;
    a.request = valid_request();
    a.request.parameter_names = {"elites"};
    a.request.parameter_values = {-0.0};
    a.request.max_wall_seconds = std::numeric_limits<double>::infinity();
    a.request.torque_limits = {150, 1630, 570, 110, 120, 10};
    ValidatedRequest v = validate_request(valid_request(), {});
    a.session = v.session->serialize();
    a.problem_revision = 3;
    a.next_batch_id = 77;
    a.evaluation_seconds = 1.25;
    a.max_worker_threads = 4;
    store.save(a);

    Checkpoint b = a;
    b.request.request_id = "req/../2 with odd characters";
    b.finished = true;
    b.final_state = 5;
    b.final_reason = "max_evaluations";
    store.save(b);
    a.next_batch_id = 78;  // replaces the first file
    store.save(a);

    CheckpointStore::Loaded loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 2u);
    const Checkpoint* la = nullptr;
    const Checkpoint* lb = nullptr;
    for (const Checkpoint& c : loaded.checkpoints)
        (c.request.request_id == "req-1" ? la : lb) = &c;
    ASSERT_TRUE(la && lb);
    EXPECT_EQ(la->next_batch_id, 78u);
    EXPECT_EQ(la->problem_revision, 3u);
    EXPECT_EQ(la->max_worker_threads, 4u);
    EXPECT_EQ(la->session, a.session);
    EXPECT_EQ(request_fingerprint(la->request), request_fingerprint(a.request));
    EXPECT_TRUE(std::signbit(la->request.parameter_values[0]));  // bits preserved
    EXPECT_EQ(la->request.scenario_yaml, a.request.scenario_yaml);
    EXPECT_EQ(la->request.torque_limits, a.request.torque_limits);
    EXPECT_FALSE(la->finished);
    EXPECT_TRUE(lb->finished);
    EXPECT_EQ(lb->final_state, 5u);
    EXPECT_EQ(lb->final_reason, "max_evaluations");
    EXPECT_EQ(lb->request.request_id, "req/../2 with odd characters");
    EXPECT_NE(request_fingerprint(la->request), request_fingerprint(lb->request));
    // The restored session continues where the saved one was.
    EXPECT_EQ(PlanSession::restore(la->session)->pending().size(), 40u);

    // Damage: a flipped byte and a truncation are reported, the other file still loads.
    std::vector<std::uint8_t> bytes = encode_checkpoint(a);
    bytes[bytes.size() / 2] ^= 1;
    EXPECT_THROW(decode_checkpoint(bytes), Error);
    bytes = encode_checkpoint(a);
    bytes[8] = 1;  // a version-1 file (byte-wise checksum) is named as such, not as damaged
    try {
        decode_checkpoint(bytes);
        ADD_FAILURE() << "a version-1 checkpoint was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("unsupported version 1"), std::string::npos)
            << e.what();
    }
    bytes = encode_checkpoint(a);
    bytes.resize(bytes.size() - 3);
    EXPECT_THROW(decode_checkpoint(bytes), Error);
    const auto write_file = [](const std::string& file, const std::vector<std::uint8_t>& data) {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data.data()), static_cast<long>(data.size()));
    };
    // A torn latest slot (a crash while writing it): the previous checkpoint is loaded.
    ASSERT_TRUE(std::filesystem::exists(store.path_for("req-1", 1)));  // req-1's second save
    write_file(store.path_for("req-1", 1), bytes);
    loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 2u);
    for (const Checkpoint& c : loaded.checkpoints) {
        if (c.request.request_id == "req-1") {
            EXPECT_EQ(c.next_batch_id, 77u);  // the first save's content
            EXPECT_EQ(c.sequence, 1u);
        }
    }
    // The next save goes to the torn slot, keeping the intact one; then it is the latest.
    a.next_batch_id = 79;
    store.save(a);
    loaded = store.load_all();
    for (const Checkpoint& c : loaded.checkpoints) {
        if (c.request.request_id == "req-1") {
            EXPECT_EQ(c.next_batch_id, 79u);
            EXPECT_EQ(c.sequence, 2u);
        }
    }
    // Both slots damaged: reported, the other request still loads.
    write_file(store.path_for("req-1", 0), bytes);
    write_file(store.path_for("req-1", 1), bytes);
    std::ofstream(store.directory() + "/leftover.ckpt.tmp.123") << "partial";
    // A second coordinator cannot open the same state directory while this one holds it.
    EXPECT_THROW(CheckpointStore{store.directory()}, Error);
    loaded = store.load_all();
    ASSERT_EQ(loaded.checkpoints.size(), 1u);
    EXPECT_EQ(loaded.checkpoints[0].request.request_id, b.request.request_id);
    ASSERT_EQ(loaded.problems.size(), 1u);
    EXPECT_NE(loaded.problems[0].find("checksum"), std::string::npos) << loaded.problems[0];

    store.remove("req-1");
    store.remove(b.request.request_id);
    EXPECT_TRUE(store.load_all().checkpoints.empty());
}

// The slot files stay open between saves: a shorter checkpoint written into an open, longer file
// must leave no tail behind, and a finished record (or remove) closes them.
TEST_F(CheckpointFiles, SlotFilesStayOpenShrinkAndCloseWhenFinished) {
    const CheckpointStore store(directory_.string());
    const std::size_t before = open_files();
    Checkpoint c;
    c.request = valid_request();
    c.session = validate_request(valid_request(), {}).session->serialize();
    c.final_reason = std::string(5000, 'x');
    store.save(c);
    store.save(c);  // both slots written and open
    EXPECT_EQ(open_files(), before + 2);
    c.final_reason = "short";
    c.next_batch_id = 5;
    store.save(c);
    store.save(c);  // both slots shorter than before
    EXPECT_EQ(open_files(), before + 2);
    const std::size_t size = encode_checkpoint(c).size();
    EXPECT_EQ(std::filesystem::file_size(store.path_for("req-1", 0)), size);
    EXPECT_EQ(std::filesystem::file_size(store.path_for("req-1", 1)), size);
    CheckpointStore::Loaded loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 1u);
    EXPECT_EQ(loaded.checkpoints[0].final_reason, "short");
    EXPECT_EQ(loaded.checkpoints[0].next_batch_id, 5u);
    EXPECT_EQ(loaded.checkpoints[0].sequence, 4u);
    EXPECT_EQ(open_files(), before);  // load_all closed them: the next save reopens
    store.save(c);
    EXPECT_EQ(open_files(), before + 1);
    // Both files removed by hand while one is open: the next saves write new files (not into
    // the unlinked inode), and the state directory holds the latest checkpoint again.
    std::filesystem::remove(store.path_for("req-1", 0));
    std::filesystem::remove(store.path_for("req-1", 1));
    c.next_batch_id = 6;
    store.save(c);
    store.save(c);
    EXPECT_TRUE(std::filesystem::exists(store.path_for("req-1", 0)));
    EXPECT_TRUE(std::filesystem::exists(store.path_for("req-1", 1)));
    loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 1u);
    EXPECT_EQ(loaded.checkpoints[0].next_batch_id, 6u);
    store.save(c);
    c.finished = true;
    store.save(c);
    EXPECT_EQ(open_files(), before);  // a finished record is final
    store.save(c);
    store.remove("req-1");
    EXPECT_EQ(open_files(), before);
    EXPECT_TRUE(store.load_all().checkpoints.empty());
}

// With more running requests than open files allowed, the least recently saved request's files
// are closed: descriptors stay bounded and every request's latest checkpoint is on disk.
TEST_F(CheckpointFiles, OpenSlotFilesAreCapped) {
    const CheckpointStore store(directory_.string(), 3);
    const std::size_t before = open_files();
    Checkpoint c;
    c.request = valid_request();
    c.session = validate_request(valid_request(), {}).session->serialize();
    std::size_t most = 0;
    for (std::uint64_t round = 1; round <= 4; ++round) {
        for (const char* id : {"a", "b", "c"}) {
            c.request.request_id = id;
            c.next_batch_id = round;
            store.save(c);
            most = std::max(most, open_files() - before);
        }
    }
    EXPECT_EQ(most, 3u);
    const CheckpointStore::Loaded loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 3u);
    for (const Checkpoint& latest : loaded.checkpoints) {
        EXPECT_EQ(latest.next_batch_id, 4u) << latest.request.request_id;
        EXPECT_EQ(latest.sequence, 4u) << latest.request.request_id;
    }
}

TEST_F(CheckpointFiles, LockIsReleasedAndTemporariesAreCleanedOnOpen) {
    const std::string dir = (directory_ / "state").string();
    {
        const CheckpointStore first(dir);
        std::ofstream(dir + "/request-00.ckpt.tmp.999") << "partial";
        EXPECT_THROW(CheckpointStore{dir}, Error);
    }
    EXPECT_TRUE(std::filesystem::exists(dir + "/request-00.ckpt.tmp.999"));
    const CheckpointStore second(dir);  // the first one's lock went with it
    EXPECT_FALSE(std::filesystem::exists(dir + "/request-00.ckpt.tmp.999"));
    EXPECT_TRUE(second.load_all().problems.empty());
}

}  // namespace

namespace {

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
