// The costs a worker puts on the wire (services/protocol/wire.hpp): every field of a breakdown
// reaches its namesake in trajswarm_idl::CostBreakdown and comes back bit for bit, and the
// receiving side refuses an EvaluationBatch whose costs do not match its candidates.
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "protocol/wire.hpp"

namespace trajswarm::coordinator {
namespace {

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// A distinct value in every field, so that two fields swapped anywhere would show.
CostBreakdown distinct_breakdown() {
    CostBreakdown b;
    b.total = 1.0 / 3.0;
    b.execution_time = 2.5;
    b.joint_distance = 3.25;
    b.cartesian_length = 4.125;
    b.singularity = 5e-17;
    b.obstacle = -0.0;
    b.unreachable_samples = 7;
    b.joint_limit_samples = 8;
    b.colliding_samples = 9;
    b.uncertified_segments = 10;
    b.penalty = 11e6;
    b.min_clearance = std::numeric_limits<double>::infinity();
    b.min_manipulability = 0.0625;
    b.feasible = true;
    b.torque_time_scale = 1.5;  // not on the wire
    b.torque_static_samples = 2;
    return b;
}

TEST(CostWire, EachFieldReachesItsNamesake) {
    const CostBreakdown b = distinct_breakdown();
    const trajswarm_idl::CostBreakdown w = to_wire(b);
    EXPECT_TRUE(same_bits(w.total(), b.total));
    EXPECT_TRUE(same_bits(w.execution_time(), b.execution_time));
    EXPECT_TRUE(same_bits(w.joint_distance(), b.joint_distance));
    EXPECT_TRUE(same_bits(w.cartesian_length(), b.cartesian_length));
    EXPECT_TRUE(same_bits(w.singularity(), b.singularity));
    EXPECT_TRUE(same_bits(w.obstacle(), b.obstacle));
    EXPECT_EQ(w.unreachable_samples(), 7u);
    EXPECT_EQ(w.joint_limit_samples(), 8u);
    EXPECT_EQ(w.colliding_samples(), 9u);
    EXPECT_EQ(w.uncertified_segments(), 10u);
    EXPECT_TRUE(same_bits(w.penalty(), b.penalty));
    EXPECT_TRUE(same_bits(w.min_clearance(), b.min_clearance));
    EXPECT_TRUE(same_bits(w.min_manipulability(), b.min_manipulability));
    EXPECT_TRUE(w.feasible());
}

TEST(CostWire, ComesBackBitForBit) {
    const CostBreakdown b = distinct_breakdown();
    const CostBreakdown back = from_wire(to_wire(b));
    EXPECT_TRUE(same_bits(back.total, b.total));
    EXPECT_TRUE(same_bits(back.execution_time, b.execution_time));
    EXPECT_TRUE(same_bits(back.joint_distance, b.joint_distance));
    EXPECT_TRUE(same_bits(back.cartesian_length, b.cartesian_length));
    EXPECT_TRUE(same_bits(back.singularity, b.singularity));
    EXPECT_TRUE(same_bits(back.obstacle, b.obstacle));  // -0 stays -0
    EXPECT_EQ(back.unreachable_samples, 7);
    EXPECT_EQ(back.joint_limit_samples, 8);
    EXPECT_EQ(back.colliding_samples, 9);
    EXPECT_EQ(back.uncertified_segments, 10);
    EXPECT_TRUE(same_bits(back.penalty, b.penalty));
    EXPECT_TRUE(same_bits(back.min_clearance, b.min_clearance));
    EXPECT_TRUE(same_bits(back.min_manipulability, b.min_manipulability));
    EXPECT_TRUE(back.feasible);
    // The torque fields stay with the worker: the receiver sees their defaults.
    EXPECT_EQ(back.torque_time_scale, 1.0);
    EXPECT_EQ(back.torque_static_samples, 0);
    // A NaN keeps its payload.
    CostBreakdown nan;
    nan.total = std::nan("7");
    EXPECT_TRUE(same_bits(from_wire(to_wire(nan)).total, nan.total));
}

TEST(CostWire, EvaluationResultsInMessageOrder) {
    trajswarm_idl::EvaluationBatch e;
    e.candidate_ids({12, 5, 9});
    for (int i = 0; i < 3; ++i) {
        CostBreakdown b = distinct_breakdown();
        b.total = 10.0 * i;
        b.colliding_samples = i;
        b.feasible = i != 1;
        e.costs().push_back(to_wire(b));
    }
    std::vector<CostBreakdown> results;
    std::string problem;
    ASSERT_TRUE(evaluation_results(e, results, problem)) << problem;
    ASSERT_EQ(results.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(results[i].total, 10.0 * i);
        EXPECT_EQ(results[i].colliding_samples, i);
        EXPECT_EQ(results[i].feasible, i != 1);
        EXPECT_EQ(results[i].execution_time, 2.5);
    }
}

TEST(CostWire, RefusesCostsThatDoNotMatchTheCandidates) {
    trajswarm_idl::EvaluationBatch e;
    e.candidate_ids({1, 2});
    e.costs({to_wire(distinct_breakdown())});
    std::vector<CostBreakdown> results;
    std::string problem;
    EXPECT_FALSE(evaluation_results(e, results, problem));
    EXPECT_EQ(problem, "costs has 1 entries for 2 candidates");
    e.costs().clear();
    EXPECT_FALSE(evaluation_results(e, results, problem));
    EXPECT_EQ(problem, "costs has 0 entries for 2 candidates");
}

}  // namespace
}  // namespace trajswarm::coordinator
