// Feasibility on the free scenario: GA, PSO and SA, 10 seeds each (see planner_feasibility.hpp).
#include "planner_feasibility.hpp"

TEST(PlannerFeasibility, FreeGa) {
    trajswarm::test::expect_feasible_for_ten_seeds("free", "ga");
}

TEST(PlannerFeasibility, FreePso) {
    trajswarm::test::expect_feasible_for_ten_seeds("free", "pso");
}

TEST(PlannerFeasibility, FreeSa) {
    trajswarm::test::expect_feasible_for_ten_seeds("free", "sa");
}
