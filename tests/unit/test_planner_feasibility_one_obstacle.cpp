// Feasibility on the one_obstacle scenario: GA, PSO and SA, 10 seeds each (see
// planner_feasibility.hpp).
#include "planner_feasibility.hpp"

TEST(PlannerFeasibility, OneObstacleGa) {
    trajswarm::test::expect_feasible_for_ten_seeds("one_obstacle", "ga");
}

TEST(PlannerFeasibility, OneObstaclePso) {
    trajswarm::test::expect_feasible_for_ten_seeds("one_obstacle", "pso");
}

TEST(PlannerFeasibility, OneObstacleSa) {
    trajswarm::test::expect_feasible_for_ten_seeds("one_obstacle", "sa");
}
