#pragma once
// Shared body of test_planner_feasibility_*.cpp: one scenario, one algorithm, seeds 1..10, the
// planner's defaults and a budget of 20,000 evaluations; every run must end feasible, and its
// dense FCL re-check collision-free and reachable, with every exported row within the limits.
// Runs stop early after kStallIterations iterations without improvement (the best cost only
// falls, and a feasible cost is far below any penalised one, so a run that is feasible when
// stopped early stays feasible with the rest of the budget; docs/results.md has the full runs).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_support.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

namespace trajswarm::test {

constexpr std::uint64_t kStallIterations = 100;

inline void expect_feasible_for_ten_seeds(const std::string& scenario_name,
                                          const std::string& algorithm) {
    const Scenario scenario = load_scenario(deploy_path("scenarios/" + scenario_name + ".yaml"));
    const CostModel model(scenario);
    int feasible = 0, certified = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        PlanOptions options;
        options.algorithm = algorithm;
        options.seed = seed;
        options.threads = 2;
        options.budget.max_evaluations = 20000;
        options.budget.stall_iterations = kStallIterations;
        const PlanResult r = plan(model, options);
        EXPECT_LE(r.evaluations, 20000u);
        EXPECT_TRUE(r.cost.feasible) << algorithm << " seed " << seed << ": cost " << r.cost.total;
        const ExportedTrajectory t = export_trajectory(model, r.x);
        const bool clear = scenario.obstacles.empty() ? std::isinf(t.dense.certified_min_clearance)
                                                      : t.dense.certified_min_clearance > 0.0;
        EXPECT_TRUE(clear) << algorithm << " seed " << seed << ": certified clearance "
                           << t.dense.certified_min_clearance;
        EXPECT_TRUE(t.dense.all_reachable) << algorithm << " seed " << seed;
        EXPECT_LE(t.max_velocity_ratio, 1.0);
        EXPECT_LE(t.max_acceleration_ratio, 1.0);
        feasible += r.cost.feasible;
        certified += r.cost.feasible && clear && t.dense.all_reachable;
    }
    EXPECT_EQ(feasible, 10) << scenario_name << " " << algorithm;
    EXPECT_EQ(certified, 10) << scenario_name << " " << algorithm;
}

}  // namespace trajswarm::test
