// Feasibility on the two_obstacles scenario: GA, PSO and SA, 10 seeds each (see
// planner_feasibility.hpp).
#include "planner_feasibility.hpp"

TEST(PlannerFeasibility, TwoObstaclesGa) {
    trajswarm::test::expect_feasible_for_ten_seeds("two_obstacles", "ga");
}

TEST(PlannerFeasibility, TwoObstaclesPso) {
    trajswarm::test::expect_feasible_for_ten_seeds("two_obstacles", "pso");
}

TEST(PlannerFeasibility, TwoObstaclesSa) {
    trajswarm::test::expect_feasible_for_ten_seeds("two_obstacles", "sa");
}
