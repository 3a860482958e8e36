#pragma once
// What the optimisation benchmarks (bench_anchors.cpp, bench_pagmo_comparison.cpp) report for the
// runs of one cell over its seeds: median, best and worst score, feasible runs, and the range of
// evaluations made.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace trajswarm::bench {

inline double median(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct SeedSummary {
    double median_cost, best_cost, worst_cost;
    int feasible;
    std::uint64_t min_evaluations, max_evaluations;
};

// Run: a run's outcome with its score (`cost`), `feasible` and `evaluations`; runs not empty.
template <typename Run>
SeedSummary summarise_seeds(const std::vector<Run>& runs) {
    std::vector<double> costs;
    SeedSummary s{};
    s.min_evaluations = std::numeric_limits<std::uint64_t>::max();
    for (const Run& run : runs) {
        costs.push_back(run.cost);
        s.feasible += run.feasible ? 1 : 0;
        s.min_evaluations = std::min(s.min_evaluations, run.evaluations);
        s.max_evaluations = std::max(s.max_evaluations, run.evaluations);
    }
    s.median_cost = median(costs);
    s.best_cost = *std::min_element(costs.begin(), costs.end());
    s.worst_cost = *std::max_element(costs.begin(), costs.end());
    return s;
}

}  // namespace trajswarm::bench
