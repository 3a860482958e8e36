// How the cost grows with obstacles (issue 18): for each scenario file, evaluations per second of
// CPU time with the broad phase and with the exhaustive loop (CollisionSearch::kExhaustive), in
// interleaved rounds, on seeded candidates (half uniform in the bounds, half near the initial
// guess); with --plan also the wall time of the same plan (PSO, seed 1, 20,000 evaluations, one
// thread) in both modes. Both modes must give the same results to the bit (checked here too).
// Usage: bench_cost_growth [--rounds R] [--plan] SCENARIO.yaml...  (docs/benchmarks.md)
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../support/cost_candidates.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

using namespace trajswarm;

namespace {

double cpu_seconds() {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
    int rounds = 5;
    bool with_plan = false;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) {
            rounds = std::max(1, std::atoi(argv[++i]));
        } else if (!std::strcmp(argv[i], "--plan")) {
            with_plan = true;
        } else {
            files.push_back(argv[i]);
        }
    }
    if (files.empty()) {
        std::fprintf(stderr, "usage: bench_cost_growth [--rounds R] [--plan] SCENARIO.yaml...\n");
        return 2;
    }
    std::printf(
        "| scenario | obstacles | in reach | evaluations/s, broad phase | exhaustive | "
        "broad / exhaustive |%s\n",
        with_plan ? " plan s, broad phase | plan s, exhaustive | best cost |" : "");
    std::printf("|---|---|---|---|---|---|%s\n", with_plan ? "---|---|---|" : "");
    for (const std::string& file : files) {
        const Scenario sc = load_scenario(file);
        const CostModel broad(sc, CollisionSearch::kBroadPhase);
        const CostModel exhaustive(sc, CollisionSearch::kExhaustive);
        CostWorkspace broad_ws(broad), exhaustive_ws(exhaustive);
        const auto xs = test::cost_candidates(broad, 256, 18);
        std::vector<double> rate_broad, rate_exhaustive;
        bool identical = true;
        for (int r = 0; r < rounds; ++r) {
            std::fprintf(stderr, "%s: round %d of %d\n", sc.name.c_str(), r + 1, rounds);
            double sum_broad = 0, sum_exhaustive = 0;
            double t0 = cpu_seconds();
            for (const auto& x : xs)
                sum_broad += evaluate(broad, x.data(), broad_ws).total;
            double t1 = cpu_seconds();
            for (const auto& x : xs)
                sum_exhaustive += evaluate(exhaustive, x.data(), exhaustive_ws).total;
            double t2 = cpu_seconds();
            identical = identical && std::memcmp(&sum_broad, &sum_exhaustive, sizeof(double)) == 0;
            rate_broad.push_back(xs.size() / (t1 - t0));
            rate_exhaustive.push_back(xs.size() / (t2 - t1));
        }
        if (!identical) {
            std::fprintf(stderr, "%s: the two modes disagree\n", file.c_str());
            return 1;
        }
        const double b = median(rate_broad), e = median(rate_exhaustive);
        std::printf("| %s | %zu | %zu | %.0f | %.0f | %.2f |", sc.name.c_str(), sc.obstacles.size(),
                    broad.broad_phase().near_obstacles().size(), b, e, b / e);
        if (with_plan) {
            PlanOptions options;
            options.algorithm = "pso";
            options.seed = 1;
            options.threads = 1;
            std::vector<double> wall_broad, wall_exhaustive;
            double cost_broad = 0, cost_exhaustive = 0;
            for (int r = 0; r < rounds; ++r) {
                std::fprintf(stderr, "%s: plan round %d of %d\n", sc.name.c_str(), r + 1, rounds);
                const PlanResult a = plan(broad, options);
                const PlanResult c = plan(exhaustive, options);
                wall_broad.push_back(a.wall_seconds);
                wall_exhaustive.push_back(c.wall_seconds);
                cost_broad = a.best_cost;
                cost_exhaustive = c.best_cost;
            }
            if (std::memcmp(&cost_broad, &cost_exhaustive, sizeof(double)) != 0) {
                std::fprintf(stderr, "%s: the plans disagree\n", file.c_str());
                return 1;
            }
            std::printf(" %.3f | %.3f | %.6f |", median(wall_broad), median(wall_exhaustive),
                        cost_broad);
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    return 0;
}
