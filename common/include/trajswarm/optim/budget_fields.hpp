#pragma once
// Budget's fields, listed once: name and member, in the struct's order. Writers and readers of a
// budget (plan-session snapshots, results files) visit this list instead of spelling the fields
// out, so a new limit is added here and nowhere else.
//
//   visit_budget_fields(budget, [](const char* name, auto& value) { ... });
//
// `value` is a std::uint64_t (counts) or a double (seconds, cost); `budget` may be const.
#include <type_traits>

#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

template <typename B, typename Visitor>
void visit_budget_fields(B& budget, Visitor&& visit) {
    static_assert(std::is_same_v<std::remove_const_t<B>, Budget>,
                  "visit_budget_fields takes a Budget");
    visit("max_evaluations", budget.max_evaluations);
    visit("max_iterations", budget.max_iterations);
    visit("max_wall_seconds", budget.max_wall_seconds);
    visit("target_cost", budget.target_cost);
    visit("stall_iterations", budget.stall_iterations);
}

}  // namespace trajswarm
