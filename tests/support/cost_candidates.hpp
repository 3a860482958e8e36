#pragma once
// Seeded random decision vectors for the cost's tests and benchmarks (test_cost_reference,
// test_collision_broad_phase, bench_cost_growth): half uniform in the bounds, half within 5% of
// the range around the initial guess (mostly reachable, so every criterion is exercised). No
// library distribution: the candidates must not depend on the standard library's implementation.
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::test {

// Uniform in [0, 1) from the generator's top 53 bits.
inline double unit(std::mt19937_64& rng) {
    return static_cast<double>(rng() >> 11) * 0x1p-53;
}

inline std::vector<Eigen::VectorXd> cost_candidates(const CostModel& model, int count,
                                                    std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    const auto& lo = model.path().lower_bounds();
    const auto& hi = model.path().upper_bounds();
    const Eigen::VectorXd guess = model.path().initial_guess();
    std::vector<Eigen::VectorXd> out;
    for (int i = 0; i < count; ++i) {
        Eigen::VectorXd x(model.dimension());
        for (int d = 0; d < model.dimension(); ++d) {
            const double u = unit(rng);
            x[d] = i % 2 == 0
                       ? lo[d] + u * (hi[d] - lo[d])
                       : std::clamp(guess[d] + 0.05 * (hi[d] - lo[d]) * (2 * u - 1), lo[d], hi[d]);
        }
        out.push_back(x);
    }
    return out;
}

}  // namespace trajswarm::test
