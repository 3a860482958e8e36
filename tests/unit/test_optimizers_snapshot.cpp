// Snapshots of the GA, PSO and SA engines: a restored engine continues bit-identically (also from a
// partly told batch), and truncated, extended or foreign snapshots are rejected with an Error.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "optimizer_test_support.hpp"
#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {
namespace {

using namespace test;  // sphere, rosenbrock, rastrigin, box, drive, expect_same_run

// ---------------------------------------------------------------------------------------------
// Snapshots.

TEST(Snapshot, RestoredEngineContinuesBitIdentically) {
    const std::vector<AlgorithmParameters> ga_variants = {
        {}, {{"selection", 1}, {"crossover", 0}}, {{"selection", 2}, {"crossover", 2}}};
    struct Variant {
        std::string algorithm;
        AlgorithmParameters overrides;
    };
    std::vector<Variant> variants;
    for (const auto& overrides : ga_variants) {
        variants.push_back({"ga", overrides});
    }
    variants.push_back({"pso", {}});
    variants.push_back({"pso", {{"topology", 1}}});
    variants.push_back({"sa", {}});
    variants.push_back({"sa", {{"initial_temperature", 5}}});
    for (const Variant& variant : variants) {
        SCOPED_TRACE(variant.algorithm + " variant");
        auto uninterrupted =
            make_optimizer(variant.algorithm, box(5, -5.12, 5.12), 17, variant.overrides);
        uninterrupted->set_initial_guess({1, 1, 1, 1, 1});
        drive(*uninterrupted, rastrigin, ~0ULL, 40);

        auto first_half =
            make_optimizer(variant.algorithm, box(5, -5.12, 5.12), 17, variant.overrides);
        first_half->set_initial_guess({1, 1, 1, 1, 1});
        drive(*first_half, rastrigin, ~0ULL, 13);
        // Also snapshot with a pending, partially told batch.
        const std::vector<Candidate> pending = first_half->ask();
        first_half->tell({pending[0].id}, {rastrigin(pending[0].x)});
        const std::vector<std::uint8_t> snapshot = first_half->serialize();
        first_half.reset();

        std::unique_ptr<Optimizer> restored = Optimizer::restore(snapshot);
        EXPECT_EQ(restored->serialize(), snapshot);
        EXPECT_EQ(restored->name(), variant.algorithm);
        EXPECT_EQ(restored->parameters(),
                  make_optimizer(variant.algorithm, box(5, -5.12, 5.12), 17, variant.overrides)
                      ->parameters());
        const std::vector<Candidate> rest = restored->ask();
        ASSERT_EQ(rest.size(), pending.size() - 1);
        EXPECT_EQ(rest.front().id, pending[1].id);
        drive(*restored, rastrigin, ~0ULL, 40);
        expect_same_run(*uninterrupted, *restored);
    }
}

TEST(Snapshot, CorruptSnapshotsAreRejected) {
    auto optimizer = make_optimizer("pso", box(3, -1, 1), 1);
    drive(*optimizer, sphere, ~0ULL, 3);
    std::vector<std::uint8_t> snapshot = optimizer->serialize();
    std::vector<std::uint8_t> truncated(snapshot.begin(), snapshot.end() - 5);
    EXPECT_THROW(Optimizer::restore(truncated), Error);
    std::vector<std::uint8_t> extended = snapshot;
    extended.push_back(0);
    EXPECT_THROW(Optimizer::restore(extended), Error);
    std::vector<std::uint8_t> wrong_magic = snapshot;
    wrong_magic[0] ^= 0xff;
    expect_error_mentioning([&] { Optimizer::restore(wrong_magic); }, "not a trajswarm");
    EXPECT_THROW(Optimizer::restore({}), Error);
}

}  // namespace
}  // namespace trajswarm
