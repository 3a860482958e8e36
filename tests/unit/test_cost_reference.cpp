// The cost against reference results recorded from the code of commit 9a6e4f8 (before issue 18's
// faster cost): seeded random candidates on every shipped scenario (deploy/scenarios/*.yaml at 64
// and 128 samples, deploy/scenarios/suite/*.yaml at their own sample count). Every field whose
// formula did not change must be bit-identical. Two changes move last bits, and what depends on
// them agrees within a tight relative tolerance (1e-12, plus 1e-15 absolute): the manipulability
// (closed-form det J instead of the LU of the Jacobian: min_manipulability, singularity) and the
// forward kinematics from the cosines and sines the IK found instead of std::cos / std::sin of
// the joints (the sphere centres, hence obstacle and min_clearance). The total follows when one
// of singularity and obstacle is non-zero. Joints, timing, lengths, penalties, every count and
// feasibility stay bit-identical. The largest relative deviations are printed.
//
// Regenerate (only when a formula changes on purpose, and say so in the commit):
//   TRAJSWARM_WRITE_COST_REFERENCE=tests/unit/data/cost_reference.txt
//   build/tests/test_cost_reference
#include <gtest/gtest.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../support/cost_candidates.hpp"
#include "test_support.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

using namespace trajswarm;

namespace {

std::string reference_path() {
    return (std::filesystem::path(__FILE__).parent_path() / "data" / "cost_reference.txt").string();
}

struct Case {
    std::string scenario;  // path relative to deploy/scenarios
    int samples;
    int candidates;
};

std::vector<Case> cases() {
    std::vector<Case> out;
    for (const char* name : {"free", "one_obstacle", "two_obstacles"}) {
        for (int samples : {64, 128})
            out.push_back({std::string(name) + ".yaml", samples, 48});
    }
    std::vector<std::string> suite;
    for (const auto& entry :
         std::filesystem::directory_iterator(test::deploy_path("scenarios/suite"))) {
        if (entry.path().extension() == ".yaml")
            suite.push_back("suite/" + entry.path().filename().string());
    }
    std::sort(suite.begin(), suite.end());
    for (const auto& name : suite)
        out.push_back({name, 0, 12});
    return out;
}

std::string key_of(const Case& c, int index) {
    return c.scenario + "/" + std::to_string(c.samples) + "/" + std::to_string(index);
}

// total execution_time joint_distance cartesian_length singularity obstacle penalty
// min_clearance min_manipulability (hex floats), then the four counts and feasible.
std::string format(const CostBreakdown& b) {
    char line[1024];
    std::snprintf(line, sizeof line, "%a %a %a %a %a %a %a %a %a %d %d %d %d %d", b.total,
                  b.execution_time, b.joint_distance, b.cartesian_length, b.singularity, b.obstacle,
                  b.penalty, b.min_clearance, b.min_manipulability, b.unreachable_samples,
                  b.joint_limit_samples, b.colliding_samples, b.uncertified_segments,
                  b.feasible ? 1 : 0);
    return line;
}

CostBreakdown parse(const std::string& text) {
    std::istringstream in(text);
    std::string f[9];
    for (auto& s : f)
        in >> s;
    CostBreakdown b;
    double* d[9] = {
        &b.total,    &b.execution_time, &b.joint_distance, &b.cartesian_length,  &b.singularity,
        &b.obstacle, &b.penalty,        &b.min_clearance,  &b.min_manipulability};
    for (int i = 0; i < 9; ++i)
        *d[i] = std::strtod(f[i].c_str(), nullptr);
    int feasible = 0;
    in >> b.unreachable_samples >> b.joint_limit_samples >> b.colliding_samples >>
        b.uncertified_segments >> feasible;
    b.feasible = feasible != 0;
    return b;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// Manipulability and what is computed from it: |new - old| within 1e-12 of the larger magnitude
// (plus 1e-15 absolute, for values that are zero up to rounding at a singularity).
bool close(double a, double b) {
    if (same_bits(a, b))
        return true;  // also +inf == +inf (no obstacle)
    return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)) + 1e-15;
}

// The largest relative deviation seen per field, for the record.
struct Deviation {
    double largest = 0;
    int differing = 0;
    void add(double got, double want) {
        if (same_bits(got, want))
            return;
        ++differing;
        const double scale = std::max(std::abs(got), std::abs(want));
        largest = std::max(largest, scale > 0 ? std::abs(got - want) / scale : 0.0);
    }
};

std::map<std::string, std::vector<CostBreakdown>> evaluate_all() {
    std::map<std::string, std::vector<CostBreakdown>> out;
    std::uint64_t seed = 1800;
    for (const Case& c : cases()) {
        Scenario sc = load_scenario(test::deploy_path("scenarios/" + c.scenario));
        if (c.samples > 0)
            sc.samples = c.samples;
        const CostModel model(sc);
        CostWorkspace ws(model);
        const auto xs = test::cost_candidates(model, c.candidates, seed++);
        for (std::size_t i = 0; i < xs.size(); ++i)
            out[key_of(c, static_cast<int>(i))].push_back(evaluate(model, xs[i].data(), ws));
    }
    return out;
}

}  // namespace

TEST(CostReference, EveryShippedScenarioMatchesTheRecordedResults) {
    const auto results = evaluate_all();
    if (const char* write = std::getenv("TRAJSWARM_WRITE_COST_REFERENCE")) {
        std::ofstream out(write);
        out << "# key total execution_time joint_distance cartesian_length singularity obstacle "
               "penalty min_clearance min_manipulability unreachable joint_limit colliding "
               "uncertified feasible\n";
        for (const auto& [key, list] : results)
            out << key << " " << format(list.front()) << "\n";
        GTEST_SKIP() << "wrote " << results.size() << " reference results to " << write;
    }
    std::ifstream in(reference_path());
    ASSERT_TRUE(in) << "missing " << reference_path();
    std::string line;
    int compared = 0, with_singularity = 0, feasible = 0, with_obstacle_term = 0;
    Deviation deviations[5];
    const char* deviation_names[5] = {"obstacle", "min_clearance", "min_manipulability",
                                      "singularity", "total"};
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        const std::size_t space = line.find(' ');
        const std::string key = line.substr(0, space);
        const CostBreakdown want = parse(line.substr(space + 1));
        const auto found = results.find(key);
        ASSERT_NE(found, results.end()) << key;
        const CostBreakdown& got = found->second.front();
        SCOPED_TRACE(key);
        EXPECT_TRUE(same_bits(got.execution_time, want.execution_time));
        EXPECT_TRUE(same_bits(got.joint_distance, want.joint_distance));
        EXPECT_TRUE(same_bits(got.cartesian_length, want.cartesian_length));
        EXPECT_TRUE(close(got.obstacle, want.obstacle))
            << got.obstacle << " against " << want.obstacle;
        EXPECT_TRUE(same_bits(got.penalty, want.penalty));
        EXPECT_TRUE(close(got.min_clearance, want.min_clearance))
            << got.min_clearance << " against " << want.min_clearance;
        EXPECT_EQ(got.unreachable_samples, want.unreachable_samples);
        EXPECT_EQ(got.joint_limit_samples, want.joint_limit_samples);
        EXPECT_EQ(got.colliding_samples, want.colliding_samples);
        EXPECT_EQ(got.uncertified_segments, want.uncertified_segments);
        EXPECT_EQ(got.feasible, want.feasible);
        EXPECT_TRUE(close(got.min_manipulability, want.min_manipulability))
            << got.min_manipulability << " against " << want.min_manipulability;
        EXPECT_TRUE(close(got.singularity, want.singularity))
            << got.singularity << " against " << want.singularity;
        if (want.singularity == 0 && got.singularity == 0 && want.obstacle == 0 &&
            got.obstacle == 0) {
            EXPECT_TRUE(same_bits(got.total, want.total));
        } else {
            EXPECT_TRUE(close(got.total, want.total)) << got.total << " against " << want.total;
        }
        with_singularity += want.singularity > 0;
        deviations[0].add(got.obstacle, want.obstacle);
        deviations[1].add(got.min_clearance, want.min_clearance);
        deviations[2].add(got.min_manipulability, want.min_manipulability);
        deviations[3].add(got.singularity, want.singularity);
        deviations[4].add(got.total, want.total);
        feasible += want.feasible;
        with_obstacle_term += want.obstacle > 0;
        ++compared;
    }
    EXPECT_EQ(compared, static_cast<int>(results.size()));
    for (int i = 0; i < 5; ++i) {
        std::printf("%s: %d of %d results differ in their last bits, largest relative %.3g\n",
                    deviation_names[i], deviations[i].differing, compared, deviations[i].largest);
    }
    // The candidates exercise every criterion (counts of the recorded file).
    EXPECT_GT(feasible, 50);
    EXPECT_GT(with_obstacle_term, 50);
    EXPECT_GT(with_singularity, 5);
}
