#pragma once
// The standard test functions of the optimiser tests (sphere, Rosenbrock, Rastrigin; minimum 0)
// and a box of bounds, shared by the engine, CMA-ES, allocation and batch-runner tests.
#include <cmath>
#include <cstddef>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm::test {

inline double sphere(const std::vector<double>& x) {
    double sum = 0.0;
    for (double v : x) {
        sum += v * v;
    }
    return sum;
}

inline double rosenbrock(const std::vector<double>& x) {
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < x.size(); ++i) {
        const double valley = x[i + 1] - x[i] * x[i];
        sum += 100.0 * valley * valley + (1.0 - x[i]) * (1.0 - x[i]);
    }
    return sum;
}

inline double rastrigin(const std::vector<double>& x) {
    constexpr double kPi = 3.14159265358979323846;
    double sum = 10.0 * static_cast<double>(x.size());
    for (double v : x) {
        sum += v * v - 10.0 * std::cos(2.0 * kPi * v);
    }
    return sum;
}

// [low, high] in every one of `dimension` coordinates.
inline Bounds box(std::size_t dimension, double low, double high) {
    return Bounds{std::vector<double>(dimension, low), std::vector<double>(dimension, high)};
}

}  // namespace trajswarm::test
