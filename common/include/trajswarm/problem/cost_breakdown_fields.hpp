#pragma once
// CostBreakdown's fields, listed once: name and member, in the struct's order. Every writer and
// reader of a breakdown (checkpoints, JSON) visits this list instead of spelling the fields out,
// so a new field is added here and nowhere else.
//
//   visit_cost_breakdown_fields(breakdown, [](const char* name, auto& value) { ... });
//
// `value` is a double, an int (counts of samples) or a bool (feasible); `breakdown` may be const.
#include <type_traits>

#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm {

template <typename Breakdown, typename Visitor>
void visit_cost_breakdown_fields(Breakdown& b, Visitor&& visit) {
    static_assert(std::is_same_v<std::remove_const_t<Breakdown>, CostBreakdown>,
                  "visit_cost_breakdown_fields takes a CostBreakdown");
    visit("total", b.total);
    visit("execution_time", b.execution_time);
    visit("joint_distance", b.joint_distance);
    visit("cartesian_length", b.cartesian_length);
    visit("singularity", b.singularity);
    visit("obstacle", b.obstacle);
    visit("unreachable_samples", b.unreachable_samples);
    visit("joint_limit_samples", b.joint_limit_samples);
    visit("colliding_samples", b.colliding_samples);
    visit("uncertified_segments", b.uncertified_segments);
    visit("penalty", b.penalty);
    visit("min_clearance", b.min_clearance);
    visit("min_manipulability", b.min_manipulability);
    visit("feasible", b.feasible);
}

}  // namespace trajswarm
