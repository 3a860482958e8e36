// Our GA, PSO and SA against pagmo2's sga, pso and simulated_annealing on the trajectory cost of
// the three shipped scenarios, at equal evaluation budgets (issue 4). Not a Google Benchmark
// program: it reports optimisation results, as a markdown table on stdout (progress on stderr).
//
// Equal budgets: every run, ours or pagmo's, is scored by the lowest cost among its first
// `budget` cost evaluations, counted by the evaluator itself. Each side is configured to spend at
// least that many (ours stop at the first iteration boundary at or past the budget, pagmo's
// generation counts are rounded up), so neither is scored on more evaluations than the other.
// Both start from the path's initial guess: ours through set_initial_guess, pagmo's as one member
// of the initial population. Our parameters are what `trajswarm plan` uses for the same budget,
// resolve_parameters(algorithm, {}, budget) (planner defaults plus budget-derived schedules);
// pagmo's are its defaults, with its population sizes set to ours (pagmo has no default for them).
// --set overrides one of our parameters for a diagnostic run (the report then says so); the
// reference figures use none.
//
// Reproduce: see docs/benchmarks.md, section "Optimisers against pagmo2 (issue 4)".
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/algorithms/simulated_annealing.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "bench_command_line.hpp"
#include "seed_summary.hpp"
#include "trajectory_problem.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/batch_runner.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

using namespace trajswarm;

namespace {

using bench::Clock;
using bench::EvaluationTrace;
using bench::seconds_since;
using bench::to_std;
using bench::TracedCostEvaluator;
using bench::TrajectoryProblem;

const char* const kScenarios[] = {"free", "one_obstacle", "two_obstacles"};

// pagmo's simulated_annealing defaults that shape its evaluation count (per evolve() call:
// n_T_adj * n_range_adj * bin_size * dimension); only n_T_adj is chosen from the budget.
constexpr unsigned kPagmoSaRangeAdjustments = 1;
constexpr unsigned kPagmoSaBinSize = 20;

struct Options {
    // 9901 = 1 + 15 x 20 x 33: pagmo's SA runs 15 whole temperature stages on the 33-dimensional
    // scenarios, so its schedule is not cut short by the budget.
    std::uint64_t budget = 9901;
    int seeds = 10;
    std::uint64_t first_seed = 1;
    std::vector<std::string> algorithms{"ga", "pso", "sa"};
    std::map<std::string, AlgorithmParameters> overrides;  // by algorithm, from --set
};

struct RunOutcome {
    double cost = 0;  // lowest cost within the budget
    bool feasible = false;
    double wall_seconds = 0;        // whole run, set-up included, same clock for both sides
    std::uint64_t evaluations = 0;  // actually made (>= budget)
    // Ours only: (wall - evaluation seconds) / wall of BatchRunner::run, the target's measure.
    double runner_overhead = std::numeric_limits<double>::quiet_NaN();
    // Both: 1 - (seconds inside the cost) / wall_seconds, set-up included.
    double run_overhead = 0;
};

Budget evaluation_budget(std::uint64_t budget) {
    Budget stop;
    stop.max_evaluations = budget;
    return stop;
}

// The planner's parameters for this budget with the --set overrides on top.
AlgorithmParameters planner_parameters(const std::string& algorithm,
                                       const AlgorithmParameters& overrides, std::uint64_t budget) {
    return resolve_parameters(algorithm, overrides, evaluation_budget(budget));
}

// Our resolved parameters, validated by the factory.
std::vector<std::pair<std::string, double>> our_parameters(const std::string& algorithm,
                                                           const AlgorithmParameters& overrides,
                                                           std::uint64_t budget) {
    return make_optimizer(algorithm, Bounds{{0.0}, {1.0}}, 0,
                          planner_parameters(algorithm, overrides, budget))
        ->parameters();
}

std::size_t our_population(const std::string& algorithm, const AlgorithmParameters& overrides,
                           std::uint64_t budget) {
    const char* key = algorithm == "ga" ? "population" : algorithm == "pso" ? "swarm_size" : "";
    for (const auto& [name, value] : our_parameters(algorithm, overrides, budget)) {
        if (name == key)
            return static_cast<std::size_t>(value);
    }
    return 1;  // SA: one current point
}

// Generations (sga, pso) or temperature stages (SA) so that pagmo spends at least the budget,
// counting the initial population's evaluations.
unsigned pagmo_iterations(const std::string& algorithm, std::uint64_t budget,
                          std::size_t population, std::size_t dimension) {
    const std::uint64_t per_iteration =
        algorithm == "sa" ? kPagmoSaRangeAdjustments * kPagmoSaBinSize * dimension : population;
    const std::uint64_t rest = budget > population ? budget - population : 0;
    return static_cast<unsigned>((rest + per_iteration - 1) / per_iteration);
}

pagmo::algorithm make_pagmo_algorithm(const std::string& algorithm, unsigned iterations,
                                      unsigned seed) {
    if (algorithm == "ga") {
        return pagmo::algorithm(pagmo::sga(iterations, .90, 1., 0.02, 1., 2u, "exponential",
                                           "polynomial", "tournament", seed));
    }
    if (algorithm == "pso") {
        return pagmo::algorithm(
            pagmo::pso(iterations, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed));
    }
    return pagmo::algorithm(pagmo::simulated_annealing(
        10., .1, iterations, kPagmoSaRangeAdjustments, kPagmoSaBinSize, 1., seed));
}

void check(bool condition, const std::string& message) {
    if (!condition) {
        std::fprintf(stderr, "bench_pagmo_comparison: %s\n", message.c_str());
        std::exit(2);
    }
}

RunOutcome run_ours(const CostModel& model, const std::string& algorithm,
                    const AlgorithmParameters& overrides, std::uint64_t seed, std::uint64_t budget,
                    BatchRunner& runner) {
    EvaluationTrace trace(budget);
    const Clock::time_point start = Clock::now();
    Bounds bounds{to_std(model.path().lower_bounds()), to_std(model.path().upper_bounds())};
    std::unique_ptr<Optimizer> optimizer =
        make_optimizer(algorithm, bounds, seed, planner_parameters(algorithm, overrides, budget));
    optimizer->set_initial_guess(to_std(model.path().initial_guess()));
    const Budget stop = evaluation_budget(budget);
    const RunResult result = runner.run(
        *optimizer, stop, [&] { return std::make_unique<TracedCostEvaluator>(model, trace); });
    RunOutcome outcome;
    outcome.wall_seconds = seconds_since(start);
    outcome.cost = trace.best_cost;
    outcome.feasible = trace.best_feasible;
    outcome.evaluations = trace.count;
    outcome.runner_overhead =
        (result.wall_seconds - result.evaluation_seconds) / result.wall_seconds;
    outcome.run_overhead = 1.0 - result.evaluation_seconds / outcome.wall_seconds;
    check(trace.count == result.evaluations && trace.count >= budget,
          "our evaluation count disagrees with the runner's");
    check(trace.count > budget || trace.best_cost == optimizer->best().cost,
          "our traced best disagrees with the optimiser's");
    return outcome;
}

RunOutcome run_pagmo(const CostModel& model, const std::string& algorithm,
                     std::size_t population_size, std::uint64_t seed, std::uint64_t budget,
                     unsigned iterations) {
    auto trace = std::make_shared<EvaluationTrace>(budget);
    const Clock::time_point start = Clock::now();
    pagmo::problem problem{TrajectoryProblem(&model, trace)};
    // Built member by member so that the initial guess is one of them without an extra
    // evaluation; the others are drawn as pagmo's population constructor does.
    pagmo::population population(problem, 0u, static_cast<unsigned>(seed));
    population.push_back(to_std(model.path().initial_guess()));
    while (population.size() < population_size) {
        population.push_back(population.random_decision_vector());
    }
    pagmo::algorithm engine =
        make_pagmo_algorithm(algorithm, iterations, static_cast<unsigned>(seed));
    population = engine.evolve(population);
    RunOutcome outcome;
    outcome.wall_seconds = seconds_since(start);
    outcome.cost = trace->best_cost;
    outcome.feasible = trace->best_feasible;
    outcome.evaluations = trace->count;
    outcome.run_overhead = 1.0 - trace->evaluation_seconds / outcome.wall_seconds;
    check(population.get_problem().get_fevals() == trace->count && trace->count >= budget,
          "pagmo's fevals disagree with the traced count");
    check(trace->count > budget || trace->best_cost == population.champion_f()[0],
          "the traced best disagrees with pagmo's champion");
    return outcome;
}

// The seeds' summary and the median wall time of their runs.
struct Summary : bench::SeedSummary {
    double median_wall;
};

Summary summarise(const std::vector<RunOutcome>& runs) {
    std::vector<double> walls;
    for (const RunOutcome& run : runs)
        walls.push_back(run.wall_seconds);
    return Summary{bench::summarise_seeds(runs), bench::median(walls)};
}

std::string evaluation_range(const Summary& s) {
    if (s.min_evaluations == s.max_evaluations)
        return std::to_string(s.min_evaluations);
    return std::to_string(s.min_evaluations) + "-" + std::to_string(s.max_evaluations);
}

const char* pagmo_name(const std::string& algorithm) {
    return algorithm == "ga" ? "sga" : algorithm == "pso" ? "pso" : "simulated_annealing";
}

std::string pagmo_settings(const std::string& algorithm, unsigned iterations,
                           std::size_t population) {
    std::ostringstream out;
    if (algorithm == "ga") {
        out << "gen=" << iterations << ", cr=0.9, eta_c=1, m=0.02, param_m=1, param_s=2, "
            << "exponential crossover, polynomial mutation, tournament; population " << population;
    } else if (algorithm == "pso") {
        out << "gen=" << iterations << ", omega=0.7298, eta1=eta2=2.05, max_vel=0.5, variant 5, "
            << "neighb_type 2 (lbest), neighb_param 4, memory=false; swarm " << population;
    } else {
        out << "Ts=10, Tf=0.1, n_T_adj=" << iterations
            << ", n_range_adj=" << kPagmoSaRangeAdjustments << ", bin_size=" << kPagmoSaBinSize
            << ", start_range=1; population 1";
    }
    return out.str();
}

std::string our_settings(const std::string& algorithm, const AlgorithmParameters& overrides,
                         std::uint64_t budget) {
    std::ostringstream out;
    const char* separator = "";
    for (const auto& [name, value] : our_parameters(algorithm, overrides, budget)) {
        out << separator << name << "=" << value << (overrides.count(name) ? " (--set)" : "");
        separator = ", ";
    }
    return out.str();
}

// Empty parts of a list are kept ("ga,,pso" names an empty algorithm, refused).
std::vector<std::string> split(const std::string& text, char separator) {
    return bench::split(text, separator, bench::EmptyParts::keep);
}

void usage(const char* program) {
    std::fprintf(stderr,
                 "usage: %s [--budget N] [--seeds N] [--first-seed N] [--algorithms LIST]\n"
                 "          [--set ALGORITHM:NAME=VALUE]...\n"
                 "  --budget N         cost evaluations per run (default 9901)\n"
                 "  --seeds N          runs per scenario, algorithm and library (default 10)\n"
                 "  --first-seed N     seeds are N, N+1, ... (default 1)\n"
                 "  --algorithms LIST  comma-separated subset of ga,pso,sa (default all)\n"
                 "  --set A:NAME=V     diagnostic: override one of our parameters, e.g.\n"
                 "                     pso:max_iterations=330 (pagmo follows our population)\n"
                 "Prints a markdown report on stdout, progress on stderr.\n",
                 program);
}

Options parse_options(int argc, char** argv) {
    const bench::CommandLine args("bench_pagmo_comparison", usage, argc, argv);
    Options options;
    args.for_each_flag([&](const std::string& flag, const std::string& value) {
        if (flag == "--budget") {
            options.budget = args.count(flag, value);
        } else if (flag == "--seeds") {
            options.seeds = static_cast<int>(args.count(flag, value, 1));
        } else if (flag == "--first-seed") {
            options.first_seed = args.count(flag, value);
        } else if (flag == "--algorithms") {
            options.algorithms = split(value, ',');
            for (const std::string& algorithm : options.algorithms) {
                if (algorithm != "ga" && algorithm != "pso" && algorithm != "sa") {
                    args.bad_usage("unknown algorithm '" + algorithm + "'");
                }
            }
        } else if (flag == "--set") {
            const std::string text = value;
            const std::size_t colon = text.find(':'), equals = text.find('=');
            if (colon == std::string::npos || equals == std::string::npos || equals < colon) {
                args.bad_usage("--set needs ALGORITHM:NAME=VALUE, got '" + text + "'");
            }
            char* end = nullptr;
            const double number = std::strtod(text.c_str() + equals + 1, &end);
            if (end == text.c_str() + equals + 1 || *end != '\0') {
                args.bad_usage("--set needs a number after '=', got '" + text + "'");
            }
            options.overrides[text.substr(0, colon)][text.substr(colon + 1, equals - colon - 1)] =
                number;
        } else {
            return false;
        }
        return true;
    });
    if (options.algorithms.empty())
        args.bad_usage("--algorithms is empty");
    return options;
}

int run_benchmark(const Options& options);

}  // namespace

int main(int argc, char** argv) {
    const Options options = parse_options(argc, argv);
    try {
        return run_benchmark(options);
    } catch (const std::exception& error) {  // bad --set names or values, unreadable scenarios
        std::fprintf(stderr, "bench_pagmo_comparison: %s\n", error.what());
        return 2;
    }
}

namespace {

int run_benchmark(const Options& options) {
    const std::size_t n_scenarios = std::size(kScenarios);
    const std::vector<std::string>& algorithms = options.algorithms;
    const std::size_t n_algorithms = algorithms.size();
    std::vector<AlgorithmParameters> overrides;
    std::vector<std::size_t> populations;
    for (const std::string& algorithm : algorithms) {
        const auto found = options.overrides.find(algorithm);
        overrides.push_back(found == options.overrides.end() ? AlgorithmParameters{}
                                                             : found->second);
        populations.push_back(our_population(algorithm, overrides.back(), options.budget));
        check(options.budget > populations.back(),
              "--budget must exceed the population size of " + algorithm);
    }
    for (const auto& [algorithm, parameters] : options.overrides) {
        check(std::find(algorithms.begin(), algorithms.end(), algorithm) != algorithms.end(),
              "--set names an algorithm that is not run: " + algorithm);
    }

    std::vector<std::unique_ptr<CostModel>> models;
    for (const char* name : kScenarios) {
        const Scenario scenario =
            load_scenario(std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/" + name + ".yaml");
        models.push_back(std::make_unique<CostModel>(scenario));
        check(models.back()->dimension() == models.front()->dimension(),
              "the scenarios must share a dimension (pagmo's SA stages are sized by it)");
    }
    const std::size_t dimension = static_cast<std::size_t>(models.front()->dimension());

    // results[scenario][algorithm][library]; library 0 ours, 1 pagmo.
    std::vector<std::vector<std::vector<std::vector<RunOutcome>>>> results(
        n_scenarios, std::vector<std::vector<std::vector<RunOutcome>>>(
                         n_algorithms, std::vector<std::vector<RunOutcome>>(2)));
    BatchRunner runner(1);
    const Clock::time_point started = Clock::now();
    const int total_runs = static_cast<int>(n_scenarios * n_algorithms) * options.seeds * 2;
    int done = 0;
    for (std::size_t s = 0; s < n_scenarios; ++s) {
        for (std::size_t a = 0; a < n_algorithms; ++a) {
            const std::string& algorithm = algorithms[a];
            const unsigned iterations =
                pagmo_iterations(algorithm, options.budget, populations[a], dimension);
            // Ours and pagmo's alternate so that a noisy neighbour slows both alike.
            for (int k = 0; k < options.seeds; ++k) {
                const std::uint64_t seed = options.first_seed + static_cast<std::uint64_t>(k);
                for (int library = 0; library < 2; ++library) {
                    const RunOutcome run = library == 0
                                               ? run_ours(*models[s], algorithm, overrides[a], seed,
                                                          options.budget, runner)
                                               : run_pagmo(*models[s], algorithm, populations[a],
                                                           seed, options.budget, iterations);
                    results[s][a][library].push_back(run);
                    std::fprintf(stderr,
                                 "[%3d/%d %6.0f s] %-13s %-3s seed %2llu %-5s cost %10.4f%s  "
                                 "%6.2f s  %llu evals\n",
                                 ++done, total_runs, seconds_since(started), kScenarios[s],
                                 algorithm.c_str(), static_cast<unsigned long long>(seed),
                                 library == 0 ? "ours" : "pagmo", run.cost,
                                 run.feasible ? "" : " (infeasible)", run.wall_seconds,
                                 static_cast<unsigned long long>(run.evaluations));
                }
            }
        }
    }

    std::printf(
        "Budget %llu cost evaluations per run, %d seeds (%llu to %llu), one thread, "
        "dimension %zu.\n\n",
        static_cast<unsigned long long>(options.budget), options.seeds,
        static_cast<unsigned long long>(options.first_seed),
        static_cast<unsigned long long>(options.first_seed + options.seeds - 1), dimension);
    if (!options.overrides.empty()) {
        std::printf(
            "**Diagnostic run: some of our parameters are overridden (--set), marked "
            "below; these are not our defaults.**\n\n");
    }
    std::printf(
        "| ours | settings (the planner's for this budget unless --set) | pagmo | settings (pagmo "
        "defaults but the "
        "budget) |\n|---|---|---|---|\n");
    for (std::size_t a = 0; a < n_algorithms; ++a) {
        const std::string& algorithm = algorithms[a];
        std::printf(
            "| %s | %s | %s | %s |\n", algorithm.c_str(),
            our_settings(algorithm, overrides[a], options.budget).c_str(), pagmo_name(algorithm),
            pagmo_settings(algorithm,
                           pagmo_iterations(algorithm, options.budget, populations[a], dimension),
                           populations[a])
                .c_str());
    }
    std::printf(
        "\nCost: lowest cost within the first %llu evaluations of a run; median, best and worst "
        "over the seeds. Wall: median seconds per run. Feasible: runs whose best point is "
        "feasible. Evaluations: made per run (the excess over the budget is not scored).\n\n",
        static_cast<unsigned long long>(options.budget));
    std::printf(
        "| scenario | algorithm | median cost ours | median cost pagmo | ours - pagmo | best "
        "ours | best pagmo | worst ours | worst pagmo | wall ours (s) | wall pagmo (s) | "
        "feasible ours | feasible pagmo | evaluations ours | evaluations pagmo |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    int losses = 0;
    for (std::size_t s = 0; s < n_scenarios; ++s) {
        for (std::size_t a = 0; a < n_algorithms; ++a) {
            const Summary ours = summarise(results[s][a][0]);
            const Summary theirs = summarise(results[s][a][1]);
            const double difference = ours.median_cost - theirs.median_cost;
            losses += difference > 0 ? 1 : 0;
            std::printf(
                "| %s | %s / %s | %.4f | %.4f | %+.4f (%+.1f%%) | %.4f | %.4f | %.4f | %.4f | "
                "%.2f | %.2f | %d/%d | %d/%d | %s | %s |\n",
                kScenarios[s], algorithms[a].c_str(), pagmo_name(algorithms[a]), ours.median_cost,
                theirs.median_cost, difference, 100.0 * difference / theirs.median_cost,
                ours.best_cost, theirs.best_cost, ours.worst_cost, theirs.worst_cost,
                ours.median_wall, theirs.median_wall, ours.feasible, options.seeds, theirs.feasible,
                options.seeds, evaluation_range(ours).c_str(), evaluation_range(theirs).c_str());
        }
    }
    std::printf(
        "\nOur median cost is higher than pagmo's in %d of %zu (scenario, algorithm) "
        "pairs.\n",
        losses, n_scenarios * n_algorithms);
    std::printf(
        "\nOverhead beyond the cost evaluation, one thread, per run; median per algorithm and "
        "median / max over all %d runs of a library:\n\n| measure |",
        static_cast<int>(n_scenarios) * options.seeds * static_cast<int>(n_algorithms));
    for (const std::string& algorithm : algorithms)
        std::printf(" %s |", algorithm.c_str());
    std::printf(" all, median | all, max | runs over 2%% |\n|---|");
    for (std::size_t a = 0; a < n_algorithms + 3; ++a)
        std::printf("---|");
    std::printf("\n");
    const struct {
        const char* label;
        int library;
        double RunOutcome::*field;
    } measures[] = {
        {"ours, BatchRunner::run: (wall - evaluation_seconds) / wall (target < 2%)", 0,
         &RunOutcome::runner_overhead},
        {"ours, whole run incl. optimiser set-up: 1 - time in the cost / wall", 0,
         &RunOutcome::run_overhead},
        {"pagmo, whole run incl. population set-up: 1 - time in the cost / wall", 1,
         &RunOutcome::run_overhead},
    };
    for (const auto& measure : measures) {
        std::printf("| %s |", measure.label);
        std::vector<double> all;
        for (std::size_t a = 0; a < n_algorithms; ++a) {
            std::vector<double> per_algorithm;
            for (std::size_t s = 0; s < n_scenarios; ++s) {
                for (const RunOutcome& run : results[s][a][measure.library]) {
                    per_algorithm.push_back(run.*measure.field);
                    all.push_back(run.*measure.field);
                }
            }
            std::printf(" %.2f%% |", 100.0 * bench::median(per_algorithm));
        }
        const auto over = std::count_if(all.begin(), all.end(), [](double f) { return f > 0.02; });
        std::printf(" %.2f%% | %.2f%% | %d/%zu |\n", 100.0 * bench::median(all),
                    100.0 * *std::max_element(all.begin(), all.end()), static_cast<int>(over),
                    all.size());
    }
    return 0;
}

}  // namespace
