// The byte format of optimiser snapshots (Optimizer::serialize) must not drift: checkpoints written
// by an earlier build and the fuzz corpus (tests/fuzz/corpus/checkpoint) hold these bytes. Every
// engine variant is run with a fixed seed and snapshotted at several points of its life (fresh,
// with a whole batch pending, mid-run with a partly told batch, later); the sizes and an FNV-1a
// checksum of those snapshots are compared with the values recorded from the field-by-field
// writer the snapshots had before they were listed once per engine (commit 7614407); the CMA-ES
// cases were recorded again when active CMA became its default (the resolved parameters gained
// `active`, and the run follows the other update), with the same single-list writer. The engines'
// arithmetic is that of the project's platform (Debian 12, x86-64, GCC -O2): on another libm the
// checksums may differ although the format is the same.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "optimizer_test_support.hpp"
#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/algorithms/cma_es.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {
namespace {

using namespace test;  // sphere, rastrigin, box, drive: optimizer_test_support.hpp

struct SnapshotDigest {
    std::uint64_t bytes = 0;
    std::uint64_t checksum = 0xcbf29ce484222325ULL;  // FNV-1a offset basis

    void add(const std::vector<std::uint8_t>& snapshot) {
        bytes += snapshot.size();
        for (std::uint8_t byte : snapshot) {
            checksum = (checksum ^ byte) * 0x100000001b3ULL;
        }
    }
};

// The snapshots of one run: fresh, whole batch pending, after 3 iterations, after `iterations`
// with one candidate of the next batch told, and that state restored and snapshotted again.
SnapshotDigest digest_of_run(Optimizer& optimizer, const CostFunction& cost,
                             std::uint64_t iterations) {
    SnapshotDigest digest;
    digest.add(optimizer.serialize());
    optimizer.ask();
    digest.add(optimizer.serialize());
    drive(optimizer, cost, ~0ULL, 3);  // re-asks the pending batch first
    digest.add(optimizer.serialize());
    drive(optimizer, cost, ~0ULL, iterations);
    const std::vector<Candidate> pending = optimizer.ask();
    optimizer.tell({pending[0].id}, {cost(pending[0].x)});
    const std::vector<std::uint8_t> mid_batch = optimizer.serialize();
    digest.add(mid_batch);
    digest.add(Optimizer::restore(mid_batch)->serialize());
    return digest;
}

struct FormatCase {
    std::string label;
    std::string algorithm;
    AlgorithmParameters overrides;
    bool initial_guess;
    CostFunction cost;
    std::uint64_t iterations;
    std::uint64_t expected_bytes;
    std::uint64_t expected_checksum;
};

// The sizes and checksums were printed by this test on commit 7614407.
const std::vector<FormatCase> kCases = {
    {"ga", "ga", {}, true, rastrigin, 12, 14152, 978344247862089529ULL},
    {"ga roulette rank, arithmetic",
     "ga",
     {{"selection", 1}, {"crossover", 0}},
     false,
     rastrigin,
     9,
     13840,
     10556645096298772234ULL},
    {"ga roulette cost, blx",
     "ga",
     {{"selection", 2}, {"crossover", 2}},
     true,
     sphere,
     7,
     13832,
     13346616607912833612ULL},
    {"pso", "pso", {}, true, rastrigin, 12, 21186, 5296907948552609988ULL},
    {"pso ring", "pso", {{"topology", 1}}, false, sphere, 8, 20810, 1686037988806625173ULL},
    {"sa", "sa", {}, true, rastrigin, 12, 4895, 17881009471558259291ULL},
    {"sa hot", "sa", {{"initial_temperature", 5}}, false, sphere, 9, 4583, 7147826332006121605ULL},
    {"cmaes", "cmaes", {}, true, rastrigin, 12, 8045, 14332584348129043835ULL},
    {"cmaes restarts",
     "cmaes",
     {{"tol_fun", 1}, {"lambda", 6}},
     false,
     sphere,
     80,
     20406,
     3613228118348809949ULL},
    {"cmaes no restarts",
     "cmaes",
     {{"tol_fun", 1}, {"lambda", 6}, {"restarts", 0}},
     false,
     sphere,
     80,
     14082,
     15334177325598550570ULL},
};

std::unique_ptr<Optimizer> make_case(const FormatCase& c) {
    auto optimizer = make_optimizer(c.algorithm, box(3, -5.12, 5.12), 29, c.overrides);
    if (c.initial_guess) {
        optimizer->set_initial_guess({1, -1, 0.5});
    }
    return optimizer;
}

TEST(SnapshotFormat, EverySnapshotMatchesTheRecordedBytes) {
    for (const FormatCase& c : kCases) {
        SCOPED_TRACE(c.label);
        auto optimizer = make_case(c);
        const SnapshotDigest digest = digest_of_run(*optimizer, c.cost, c.iterations);
        EXPECT_EQ(digest.bytes, c.expected_bytes);
        EXPECT_EQ(digest.checksum, c.expected_checksum);
        if (c.label == "cmaes restarts") {  // the restart path is covered
            EXPECT_GT(dynamic_cast<const CmaEs&>(*optimizer).restarts(), 0u);
        }
        if (c.label == "cmaes no restarts") {
            EXPECT_GT(dynamic_cast<const CmaEs&>(*optimizer).stops_detected(), 0u);
        }
    }
}

// Every field is read with a check: any prefix of a snapshot (a file cut short anywhere) and a
// snapshot with a byte appended are rejected with an Error, never half-restored.
TEST(SnapshotFormat, EveryTruncationIsRejected) {
    for (const FormatCase& c : kCases) {
        SCOPED_TRACE(c.label);
        auto optimizer = make_case(c);
        digest_of_run(*optimizer, c.cost, c.iterations);  // ends with a partly told batch
        const std::vector<std::uint8_t> snapshot = optimizer->serialize();
        for (std::size_t size = 0; size < snapshot.size(); ++size) {
            const std::vector<std::uint8_t> prefix(snapshot.begin(), snapshot.begin() + size);
            ASSERT_THROW(Optimizer::restore(prefix), Error) << size << " of " << snapshot.size();
        }
        std::vector<std::uint8_t> extended = snapshot;
        extended.push_back(0);
        EXPECT_THROW(Optimizer::restore(extended), Error);
        EXPECT_EQ(Optimizer::restore(snapshot)->serialize(), snapshot);
    }
}

}  // namespace
}  // namespace trajswarm
