// The engines' steady-state iterations allocate nothing: ask into a reused batch, and tell, once
// the buffers have held a batch (the runner's hot loop; docs/benchmarks.md, runner overhead).
// Counts every operator new of this executable, so each check covers only the calls it brackets.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "test_functions.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {
namespace {

using test::sphere;

struct Counts {
    long ask = 0;
    long tell = 0;
    long history_growths = 0;  // the history vector's reallocations, amortised by design
};

// Warms the engine up, then counts the allocations of `iterations` asks and tells.
Counts count_allocations(Optimizer& optimizer, int iterations) {
    std::vector<Candidate> batch;
    std::vector<std::uint64_t> ids;
    std::vector<double> costs;
    ids.reserve(1000);
    costs.reserve(1000);
    Counts counts;
    for (int iteration = 0; iteration < 10 + iterations; ++iteration) {
        const long before_ask = trajswarm::test::allocation_count();
        optimizer.ask(batch);
        const long after_ask = trajswarm::test::allocation_count();
        ids.clear();
        costs.clear();
        for (const Candidate& candidate : batch) {
            ids.push_back(candidate.id);
            costs.push_back(sphere(candidate.x));
        }
        const std::size_t history_capacity = optimizer.history().capacity();
        const long before_tell = trajswarm::test::allocation_count();
        optimizer.tell(ids, costs);
        const long after_tell = trajswarm::test::allocation_count();
        if (iteration >= 10) {
            counts.ask += after_ask - before_ask;
            counts.tell += after_tell - before_tell;
            counts.history_growths += optimizer.history().capacity() != history_capacity;
        }
    }
    return counts;
}

TEST(Allocations, SteadyStateAskAndTellAllocateNothing) {
    const Bounds bounds{std::vector<double>(33, -1.0), std::vector<double>(33, 1.0)};
    const std::vector<std::pair<std::string, AlgorithmParameters>> cases = {
        {"ga", {}},
        {"ga", {{"population", 41}, {"tournament_size", 5}}},  // odd child count
        {"ga", {{"selection", 1}, {"crossover", 2}}},
        {"pso", {}},
        {"pso", {{"topology", 1}}},
        {"sa", {}}};
    for (const auto& [algorithm, overrides] : cases) {
        SCOPED_TRACE(algorithm);
        auto optimizer = make_optimizer(algorithm, bounds, 3, overrides);
        const Counts counts = count_allocations(*optimizer, 100);
        EXPECT_EQ(counts.ask, 0);
        EXPECT_EQ(counts.tell, counts.history_growths);  // one record per iteration, amortised
        EXPECT_GT(counts.history_growths, 0);            // 100 records: at least one growth
    }
}

TEST(Allocations, TheCounterSeesAllocations) {
    // Negative control: the asks that build the buffers do allocate, and are counted.
    auto optimizer = make_optimizer("ga", Bounds{{0.0, 0.0}, {1.0, 1.0}}, 1);
    std::vector<Candidate> batch;
    const long before = trajswarm::test::allocation_count();
    optimizer->ask(batch);
    EXPECT_GT(trajswarm::test::allocation_count() - before, 40);  // at least one buffer per member
}

}  // namespace
}  // namespace trajswarm
