// Example 03: drive an optimisation engine yourself, with ask/tell.
//
// The engines (GA, PSO, SA, CMA-ES) never evaluate anything: ask() hands out the candidates of
// the current iteration, you evaluate them wherever you like (here: one thread, in order; the
// planner uses a thread pool, the coordinator uses workers over DDS) and tell() the costs back.
// A seed makes the run reproducible bit for bit; the Budget decides when to stop.
//
//   trajswarm_example_ask_tell SCENARIO.yaml [ALGORITHM] [MAX_EVALUATIONS]
//
// ALGORITHM is one of ga, pso, sa, cmaes (default pso), MAX_EVALUATIONS defaults to 2,000.
// Prints one line per 10 iterations and the best cost found. Exit codes: 0 done, 2 bad input.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/plan_defaults.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

int main(int argc, char** argv) {
    if (argc < 2 || argc > 4) {
        std::fprintf(stderr, "usage: %s SCENARIO.yaml [ALGORITHM] [MAX_EVALUATIONS]\n", argv[0]);
        return 2;
    }
    try {
        const trajswarm::Scenario scenario = trajswarm::load_scenario(argv[1]);
        const trajswarm::CostModel model(scenario);
        trajswarm::CostWorkspace workspace(model);

        // The engine: by name from the registry, over the path model's search box, seeded.
        const std::string algorithm = argc > 2 ? argv[2] : "pso";
        trajswarm::Budget budget;
        budget.max_evaluations = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 2000;
        trajswarm::validate_budget(budget);
        const std::uint64_t seed = 1;
        std::unique_ptr<trajswarm::Optimizer> engine =
            trajswarm::make_optimizer(algorithm, trajswarm::search_bounds(model.path()), seed,
                                      trajswarm::resolve_parameters(algorithm, {}, budget));
        const Eigen::VectorXd guess = model.path().initial_guess();
        engine->set_initial_guess(std::vector<double>(guess.data(), guess.data() + guess.size()));

        // The loop: ask, evaluate, tell, until the budget says stop.
        std::vector<trajswarm::Candidate> batch;
        std::vector<std::uint64_t> ids;
        std::vector<double> costs;
        while (trajswarm::check_stop(budget, *engine, 0.0) == trajswarm::StopReason::none) {
            engine->ask(batch);
            // The budget is a hard limit, as in `trajswarm plan`: a batch that would take the
            // count over it is not evaluated (the engine's own check allows one batch more).
            if (engine->evaluations() + batch.size() > budget.max_evaluations) {
                break;
            }
            ids.clear();
            costs.clear();
            for (const trajswarm::Candidate& candidate : batch) {
                ids.push_back(candidate.id);
                costs.push_back(trajswarm::evaluate(model, candidate.x.data(), workspace).total);
            }
            engine->tell(ids, costs);  // completes the iteration once every id has its cost
            if (engine->iteration() % 10 == 0) {
                std::printf("iteration %llu: %llu evaluations, best %.6f\n",
                            static_cast<unsigned long long>(engine->iteration()),
                            static_cast<unsigned long long>(engine->evaluations()),
                            engine->best().cost);
            }
        }
        const trajswarm::CostBreakdown best =
            trajswarm::evaluate_checked(model, engine->best().x, workspace);
        std::printf("%s, seed %llu: best cost %.17g after %llu evaluations (%s)\n",
                    algorithm.c_str(), static_cast<unsigned long long>(seed), best.total,
                    static_cast<unsigned long long>(engine->evaluations()),
                    best.feasible ? "feasible" : "infeasible");
        return 0;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "error: %s\n", error.what());
        return 2;
    }
}
