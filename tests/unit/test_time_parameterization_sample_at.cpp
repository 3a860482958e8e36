// sample_at: the interpolant between the samples of a timed path, against the quintic Hermite
// segments rebuilt independently (time_parameterization_test_support.hpp), and its rates against
// its own positions and velocities.
#include "trajswarm/path/time_parameterization.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "time_parameterization_test_support.hpp"

namespace trajswarm {
namespace {

using namespace test;

TEST(TimeParameterization, SampleAtReproducesSamplesAndRespectsBetweenSampleBounds) {
    std::mt19937 rng(31);
    const SinePath path = random_path(rng, 6);
    const Limits limits = random_limits(rng, 6);
    TimeParameterizationWorkspace ws;
    for (AccelerationCheck check : kBothChecks) {
        std::printf(
            "%s: N, max relative excess between samples (acceleration, velocity)\n",
            check == AccelerationCheck::kAtSegmentStart ? "kAtSegmentStart" : "kAtBothSegmentEnds");
        SegmentBounds excess_at_64{0.0, 0.0};
        for (int N : {64, 256, 1024}) {
            const Eigen::MatrixXd q = path.sample(N);
            const double T = run(q, limits, ws, check);
            double p[6], v[6], a[6];
            for (int k = 0; k < N; ++k) {
                ws.sample_at(ws.times()[k], p, v, a);
                for (int j = 0; j < 6; ++j) {
                    EXPECT_NEAR(p[j], q(j, k), 1e-12);
                    EXPECT_NEAR(v[j], ws.velocities()(j, k), 1e-9 * limits.vmax[j]);
                    EXPECT_NEAR(a[j], ws.accelerations()(j, k), 1e-9 * limits.amax[j]);
                }
            }
            ws.sample_at(-1.0, p, v, a);
            EXPECT_EQ(p[0], q(0, 0));
            ws.sample_at(T + 1.0, p, v, a);
            EXPECT_NEAR(p[0], q(0, N - 1), 1e-12);
            EXPECT_NEAR(v[0], 0.0, 1e-12);
            // Dense sampling inside every segment: sample_at against the interpolant rebuilt
            // here with s(t) = s_k + sdot_k tau + u_k tau^2 / 2, and against the bounds.
            double acceleration_excess = 0.0, velocity_excess = 0.0;
            const double ds = 1.0 / (N - 1);
            for (int k = 0; k + 1 < N; ++k) {
                SegmentBounds bounds[6];
                SegmentQuintic quintics[6];
                for (int j = 0; j < 6; ++j) {
                    bounds[j] = between_sample_bounds(limits, ws, j, k);
                    quintics[j] = segment_quintic(ws, j, k);
                }
                const double sdot_k = std::sqrt(ws.path_speed_squared()[k]);
                const double u = ws.path_acceleration()[k];
                for (int i = 1; i < 16; ++i) {
                    const double tau = (ws.times()[k + 1] - ws.times()[k]) * i / 16;
                    ws.sample_at(ws.times()[k] + tau, p, v, a);
                    const double sigma = (sdot_k * tau + 0.5 * u * tau * tau) / ds;
                    const double sdot = sdot_k + u * tau;
                    for (int j = 0; j < 6; ++j) {
                        const double q1 = quintics[j].derivative(1, sigma);
                        const double q2 = quintics[j].derivative(2, sigma);
                        EXPECT_NEAR(p[j], quintics[j].derivative(0, sigma), 1e-9);
                        EXPECT_NEAR(v[j], q1 * sdot, 1e-8 * limits.vmax[j]);
                        EXPECT_NEAR(a[j], q1 * u + q2 * sdot * sdot, 1e-7 * limits.amax[j]);
                        EXPECT_LE(std::abs(a[j]), bounds[j].acceleration)
                            << "N=" << N << " k=" << k;
                        EXPECT_LE(std::abs(v[j]), bounds[j].velocity) << "N=" << N << " k=" << k;
                    }
                    acceleration_excess = std::max(acceleration_excess, excess(a, limits.amax));
                    velocity_excess = std::max(velocity_excess, excess(v, limits.vmax));
                }
            }
            std::printf("  N=%4d  %.4f  %.2e\n", N, acceleration_excess, velocity_excess);
            if (N == 64) {
                excess_at_64 = {acceleration_excess, velocity_excess};
            }
            if (N == 1024) {
                // First and second order in ds: a 16x finer grid must divide the excess by
                // clearly more than 1 and 16 respectively (asymptotically 16 and 256).
                EXPECT_LT(acceleration_excess, excess_at_64.acceleration / 3);
                EXPECT_LT(velocity_excess, excess_at_64.velocity / 64);
            }
        }
    }
}

// sample_at's rates are the time derivatives of its positions and velocities: integrating them
// with the trapezoid rule over a fine grid (error O(h^2) plus O(h) at the few acceleration jumps)
// reproduces the sampled values.
TEST(TimeParameterization, SampleAtRatesIntegrateToItsPositionsAndVelocities) {
    std::mt19937 rng(8);
    const SinePath path = random_path(rng, 6);
    const Limits limits = random_limits(rng, 6);
    TimeParameterizationWorkspace ws;
    const double T = run(path.sample(128), limits, ws);
    const int steps = 100000;
    const double h = T / steps;
    double p_prev[6], v_prev[6], a_prev[6], p[6], v[6], a[6];
    ws.sample_at(0.0, p_prev, v_prev, a_prev);
    double p_integrated[6], v_integrated[6];
    std::copy(p_prev, p_prev + 6, p_integrated);
    std::copy(v_prev, v_prev + 6, v_integrated);
    double worst_position = 0.0, worst_velocity = 0.0;
    for (int i = 1; i <= steps; ++i) {
        ws.sample_at(h * i, p, v, a);
        for (int j = 0; j < 6; ++j) {
            p_integrated[j] += 0.5 * h * (v_prev[j] + v[j]);
            v_integrated[j] += 0.5 * h * (a_prev[j] + a[j]);
            worst_position = std::max(worst_position, std::abs(p_integrated[j] - p[j]));
            worst_velocity =
                std::max(worst_velocity, std::abs(v_integrated[j] - v[j]) / limits.vmax[j]);
        }
        std::copy(p, p + 6, p_prev);
        std::copy(v, v + 6, v_prev);
        std::copy(a, a + 6, a_prev);
    }
    EXPECT_LT(worst_position, 1e-6);
    EXPECT_LT(worst_velocity, 1e-3);
    // At the end the motion is back at rest on the last sample.
    EXPECT_NEAR(p[0], path.value(0, 1.0), 1e-12);
    EXPECT_NEAR(v[0], 0.0, 1e-12);
}

}  // namespace
}  // namespace trajswarm
