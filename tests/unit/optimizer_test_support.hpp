#pragma once
// What the GA, PSO and SA engine tests (test_optimizers*.cpp) share: a plain sequential driver
// that counts candidates outside the bounds, bit-for-bit comparison of two runs, and the check
// that an action throws an Error naming what is wrong.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm::test {

using CostFunction = std::function<double(const std::vector<double>&)>;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline bool bitwise_equal(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

inline bool within_bounds(const std::vector<double>& x, const Bounds& bounds) {
    if (x.size() != bounds.dimension()) {
        return false;
    }
    for (std::size_t d = 0; d < x.size(); ++d) {
        if (!(x[d] >= bounds.lower[d] && x[d] <= bounds.upper[d])) {
            return false;
        }
    }
    return true;
}

// Plain sequential driver: ask, evaluate in order, tell everything at once. Checks the bounds of
// every candidate it is given and counts violations.
struct DriveResult {
    std::size_t candidates = 0;
    std::size_t out_of_bounds = 0;
};

inline DriveResult drive(Optimizer& optimizer, const CostFunction& cost,
                         std::uint64_t max_evaluations, std::uint64_t max_iterations = 0) {
    DriveResult result;
    while (optimizer.evaluations() < max_evaluations &&
           (max_iterations == 0 || optimizer.iteration() < max_iterations)) {
        const std::vector<Candidate> batch = optimizer.ask();
        if (batch.empty()) {
            break;
        }
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        for (const Candidate& candidate : batch) {
            ++result.candidates;
            if (!within_bounds(candidate.x, optimizer.bounds())) {
                ++result.out_of_bounds;
            }
            ids.push_back(candidate.id);
            costs.push_back(cost(candidate.x));
        }
        optimizer.tell(ids, costs);
    }
    return result;
}

inline void expect_same_run(const Optimizer& a, const Optimizer& b) {
    ASSERT_EQ(a.iteration(), b.iteration());
    EXPECT_EQ(a.evaluations(), b.evaluations());
    EXPECT_TRUE(bitwise_equal(a.best().cost, b.best().cost))
        << a.best().cost << " vs " << b.best().cost;
    ASSERT_EQ(a.best().x.size(), b.best().x.size());
    for (std::size_t d = 0; d < a.best().x.size(); ++d) {
        EXPECT_TRUE(bitwise_equal(a.best().x[d], b.best().x[d])) << "coordinate " << d;
    }
    ASSERT_EQ(a.history().size(), b.history().size());
    for (std::size_t i = 0; i < a.history().size(); ++i) {
        const IterationRecord& ra = a.history()[i];
        const IterationRecord& rb = b.history()[i];
        EXPECT_EQ(ra.iteration, rb.iteration);
        EXPECT_EQ(ra.evaluations, rb.evaluations);
        EXPECT_TRUE(bitwise_equal(ra.best_cost, rb.best_cost)) << "history " << i;
        EXPECT_TRUE(bitwise_equal(ra.mean_cost, rb.mean_cost)) << "history " << i;
    }
    EXPECT_EQ(a.serialize(), b.serialize());
}

inline void expect_error_mentioning(const std::function<void()>& action,
                                    const std::string& needle) {
    try {
        action();
        ADD_FAILURE() << "expected an Error mentioning '" << needle << "'";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find(needle), std::string::npos)
            << "message: " << error.what() << " (expected to mention '" << needle << "')";
    }
}

inline const std::vector<std::string> kAlgorithms = {"ga", "pso", "sa"};

}  // namespace trajswarm::test
