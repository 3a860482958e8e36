// Our engines (GA, PSO, SA, CMA-ES) against stronger pagmo2 anchors than bench_pagmo_comparison's
// (issue 16, item 3): cmaes (lambda default and doubled), xnes, de1220 (NP 15 and 30) and sade,
// at several evaluation budgets, on the shipped scenarios and on every scenario of the folders
// given with --scenario-dir. Not a Google Benchmark program: it reports optimisation results, as
// markdown on stdout (progress on stderr).
//
// Scoring as in bench_pagmo_comparison.cpp (trajectory_problem.hpp): a run's score is the lowest
// cost among its first `budget` evaluations, counted by the evaluator. Both sides start from the
// path's initial guess (ours through set_initial_guess, pagmo's as one member of the initial
// population). Our parameters are `trajswarm plan`'s for the budget (resolve_parameters); the
// anchors' are pagmo's defaults except the population sizes named in their labels, sigma0 0.3 for
// cmaes (issue 16's setting) and force_bounds on for cmaes and xnes (the cost is only defined in
// the box). An anchor that stops on its own tolerances (ftol, xtol) before the budget is spent is
// evolved again from its final population until it is (pagmo's evolve without memory restarts
// its adaptation), so every run is scored on the whole budget; one whose population has converged
// (pagmo then returns before evaluating anything) is restarted with its best member and fresh
// random members (same population size); the progress line counts those restarts.
//
// Per (scenario, budget): median, best and worst score over the seeds, feasible runs (best point
// feasible), evaluations made, and for each of ours the two-sided Wilcoxon rank-sum p-value
// against the anchor with the lowest median (exact, conditional on ties).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de1220.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "bench_command_line.hpp"
#include "seed_summary.hpp"
#include "trajectory_problem.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/batch_runner.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"

using namespace trajswarm;
using bench::Clock;
using bench::EvaluationTrace;
using bench::seconds_since;
using bench::to_std;

namespace {

// An anchor: a pagmo algorithm and its population size, e.g. "cmaes:14" (0 = the CMA-ES default
// 4 + floor(3 ln n), "cmaes:2x" = twice it).
struct Anchor {
    std::string algorithm;   // cmaes, xnes, de1220, sade
    std::string population;  // a number, "default" or "2x"
    std::string label() const { return algorithm + ":" + population; }
};

// One of ours: an engine and overrides of the planner's parameters, e.g. "cmaes:lambda=28"
// (parameters after the engine, each NAME=VALUE, separated by ':').
struct OurEngine {
    std::string algorithm;
    AlgorithmParameters overrides;
    std::string text;  // as given, the report's label
    const std::string& label() const { return text; }
};

struct Options {
    std::vector<std::uint64_t> budgets{9901, 20000, 100000};
    int seeds = 10;
    std::uint64_t first_seed = 1;
    std::vector<OurEngine> ours{
        {"ga", {}, "ga"}, {"pso", {}, "pso"}, {"sa", {}, "sa"}, {"cmaes", {}, "cmaes"}};
    std::vector<Anchor> anchors{{"cmaes", "default"}, {"cmaes", "2x"},  {"xnes", "default"},
                                {"de1220", "15"},     {"de1220", "30"}, {"sade", "15"}};
    std::vector<std::string> shipped{"free", "one_obstacle", "two_obstacles"};
    std::vector<std::string> scenario_dirs;
    // Best known cost per scenario (tests/bench/data/best_known.tsv): the gap column.
    std::string best_known_file =
        std::string(TRAJSWARM_DEPLOY_DIR) + "/../tests/bench/data/best_known.tsv";
};

// A scenario's best known cost and what found it (a line of best_known.tsv).
struct BestKnown {
    double cost = 0;
    std::string found_by;  // algorithm, seed, evaluations
};

struct RunOutcome {
    double cost = 0;
    bool feasible = false;
    std::uint64_t evaluations = 0;
    double wall_seconds = 0;
    unsigned evolve_calls = 0;  // anchors: evolve() calls needed to spend the budget
    unsigned restarts = 0;      // anchors: restarts after converging (best kept, rest redrawn)
};

struct NamedScenario {
    std::string name;
    std::unique_ptr<CostModel> model;
};

std::size_t cma_default_lambda(std::size_t dimension) {
    return 4 + static_cast<std::size_t>(std::floor(3.0 * std::log(static_cast<double>(dimension))));
}

std::size_t anchor_population(const Anchor& anchor, std::size_t dimension) {
    if (anchor.population == "default") {
        return cma_default_lambda(dimension);
    }
    if (anchor.population == "2x") {
        return 2 * cma_default_lambda(dimension);
    }
    return static_cast<std::size_t>(std::stoul(anchor.population));
}

pagmo::algorithm make_anchor(const Anchor& anchor, unsigned generations, unsigned seed) {
    if (anchor.algorithm == "cmaes") {
        return pagmo::algorithm(
            pagmo::cmaes(generations, -1, -1, -1, -1, 0.3, 1e-6, 1e-6, false, true, seed));
    }
    if (anchor.algorithm == "xnes") {
        return pagmo::algorithm(
            pagmo::xnes(generations, -1, -1, -1, -1, 1e-6, 1e-6, false, true, seed));
    }
    if (anchor.algorithm == "de1220") {
        return pagmo::algorithm(pagmo::de1220(generations,
                                              pagmo::de1220_statics<void>::allowed_variants, 1u,
                                              1e-6, 1e-6, false, seed));
    }
    return pagmo::algorithm(pagmo::sade(generations, 2u, 1u, 1e-6, 1e-6, false, seed));
}

void fail(const std::string& message) {
    std::fprintf(stderr, "bench_anchors: %s\n", message.c_str());
    std::exit(2);
}

RunOutcome run_ours(const CostModel& model, const OurEngine& engine, std::uint64_t seed,
                    std::uint64_t budget, BatchRunner& runner) {
    const std::string& algorithm = engine.algorithm;
    EvaluationTrace trace(budget);
    const Clock::time_point start = Clock::now();
    Budget stop;
    stop.max_evaluations = budget;
    Bounds bounds{to_std(model.path().lower_bounds()), to_std(model.path().upper_bounds())};
    std::unique_ptr<Optimizer> optimizer = make_optimizer(
        algorithm, bounds, seed, resolve_parameters(algorithm, engine.overrides, stop));
    optimizer->set_initial_guess(to_std(model.path().initial_guess()));
    runner.run(*optimizer, stop,
               [&] { return std::make_unique<bench::TracedCostEvaluator>(model, trace); });
    RunOutcome outcome;
    outcome.wall_seconds = seconds_since(start);
    outcome.cost = trace.best_cost;
    outcome.feasible = trace.best_feasible;
    outcome.evaluations = trace.count;
    if (trace.count < budget) {
        fail("our " + engine.label() + " made only " + std::to_string(trace.count) +
             " evaluations");
    }
    return outcome;
}

RunOutcome run_anchor(const CostModel& model, const Anchor& anchor, std::uint64_t seed,
                      std::uint64_t budget) {
    auto trace = std::make_shared<EvaluationTrace>(budget);
    const Clock::time_point start = Clock::now();
    const std::size_t population_size =
        anchor_population(anchor, static_cast<std::size_t>(model.dimension()));
    pagmo::problem problem{bench::TrajectoryProblem(&model, trace)};
    pagmo::population population(problem, 0u, static_cast<unsigned>(seed));
    population.push_back(to_std(model.path().initial_guess()));
    while (population.size() < population_size) {
        population.push_back(population.random_decision_vector());
    }
    unsigned call = 0;
    RunOutcome outcome;
    while (trace->count < budget) {
        const std::uint64_t before = trace->count;
        const std::uint64_t rest = budget - trace->count;
        const unsigned generations =
            static_cast<unsigned>((rest + population_size - 1) / population_size);
        // A different seed per call, derived from the run's, so that a re-evolve is not a replay.
        pagmo::algorithm engine =
            make_anchor(anchor, generations, static_cast<unsigned>(seed * 1000 + call++));
        population = engine.evolve(population);
        if (trace->count == before) {
            // Converged within ftol/xtol: pagmo then stops before its first generation, so an
            // evolve from this population would never spend the budget. Restart as a user would:
            // keep the best member, draw the others afresh (seeded from the run's seed).
            if (++outcome.restarts > 100000) {
                fail(anchor.label() + " made no evaluation after 100000 restarts");
            }
            pagmo::population fresh(population.get_problem(), 0u,
                                    static_cast<unsigned>(seed * 1000 + call));
            const auto best = population.best_idx();
            fresh.push_back(population.get_x()[best], population.get_f()[best]);
            while (fresh.size() < population_size) {
                fresh.push_back(fresh.random_decision_vector());
            }
            population = std::move(fresh);
        }
    }
    outcome.wall_seconds = seconds_since(start);
    outcome.cost = trace->best_cost;
    outcome.feasible = trace->best_feasible;
    outcome.evaluations = trace->count;
    outcome.evolve_calls = call;
    return outcome;
}

// Two-sided Wilcoxon rank-sum (Mann-Whitney) p-value of samples a and b, exact and conditional
// on ties: the rank sum of a (midranks, doubled to integers) against its distribution over every
// choice of |a| of the pooled values, counted by dynamic programming.
double rank_sum_p_value(const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<std::pair<double, int>> pooled;
    for (double v : a)
        pooled.push_back({v, 0});
    for (double v : b)
        pooled.push_back({v, 1});
    std::sort(pooled.begin(), pooled.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    const std::size_t n = pooled.size();
    std::vector<long> doubled_rank(n);
    for (std::size_t i = 0; i < n;) {
        std::size_t j = i;
        while (j < n && pooled[j].first == pooled[i].first)
            ++j;
        for (std::size_t k = i; k < j; ++k)
            doubled_rank[k] = static_cast<long>(i + j + 1);
        i = j;
    }
    long observed = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (pooled[i].second == 0)
            observed += doubled_rank[i];
    }
    const std::size_t m = a.size();
    const long max_sum = static_cast<long>(n * (n + 1));
    // ways[k][s]: subsets of size k with doubled rank sum s (as doubles: counts up to C(n, m)).
    std::vector<std::vector<double>> ways(m + 1, std::vector<double>(max_sum + 1, 0.0));
    ways[0][0] = 1.0;
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = std::min(m, i + 1); k >= 1; --k) {
            for (long s = max_sum; s >= doubled_rank[i]; --s) {
                ways[k][s] += ways[k - 1][s - doubled_rank[i]];
            }
        }
    }
    double total = 0, low = 0, high = 0;
    for (long s = 0; s <= max_sum; ++s) {
        total += ways[m][s];
        if (s <= observed)
            low += ways[m][s];
        if (s >= observed)
            high += ways[m][s];
    }
    return std::min(1.0, 2.0 * std::min(low, high) / total);
}

// Empty parts of a list are skipped ("a,,b" is a, b).
std::vector<std::string> split(const std::string& text, char separator) {
    return bench::split(text, separator, bench::EmptyParts::skip);
}

void usage(const char* program) {
    std::fprintf(
        stderr,
        "usage: %s [--budgets LIST] [--seeds N] [--first-seed N] [--ours LIST]\n"
        "          [--anchors LIST] [--scenarios LIST] [--scenario-dir DIR]...\n"
        "          [--best-known FILE]\n"
        "  --budgets LIST      comma-separated evaluation budgets (default 9901,20000,100000)\n"
        "  --seeds N           runs per scenario, budget and engine (default 10)\n"
        "  --first-seed N      seeds are N, N+1, ... (default 1)\n"
        "  --ours LIST         our engines, subset of %s (default all), each optionally\n"
        "                      with planner parameters ENGINE:NAME=VALUE[:NAME=VALUE...],\n"
        "                      e.g. cmaes,cmaes:lambda=28; 'none' for the anchors only\n"
        "  --anchors LIST      pagmo anchors ALGORITHM:POPULATION, ALGORITHM one of cmaes, xnes,\n"
        "                      de1220, sade; POPULATION a number, 'default' (4 + floor(3 ln n))\n"
        "                      or '2x' (default cmaes:default,cmaes:2x,xnes:default,de1220:15,\n"
        "                      de1220:30,sade:15; 'none' for ours only)\n"
        "  --scenarios LIST    shipped scenarios to run (default free,one_obstacle,two_obstacles;\n"
        "                      'none' for none)\n"
        "  --scenario-dir DIR  also every *.yaml of DIR (repeatable)\n"
        "  --best-known FILE   best known cost per scenario, for the gap column (default\n"
        "                      tests/bench/data/best_known.tsv; 'none' for no gap column)\n"
        "Prints a markdown report on stdout, progress on stderr.\n",
        program, available_algorithm_list().c_str());
}

Options parse_options(int argc, char** argv) {
    const bench::CommandLine args("bench_anchors", usage, argc, argv);
    Options o;
    args.for_each_flag([&](const std::string& flag, const std::string& value) {
        if (flag == "--budgets") {
            o.budgets.clear();
            for (const std::string& b : split(value, ',')) {
                o.budgets.push_back(args.count(flag, b));
            }
        } else if (flag == "--seeds") {
            o.seeds = static_cast<int>(args.count(flag, value, 1));
        } else if (flag == "--first-seed") {
            o.first_seed = args.count(flag, value);
        } else if (flag == "--ours") {
            o.ours.clear();
            const std::vector<std::string> known = available_algorithms();
            // 'none': anchors only (they do not depend on our engines, so their figures can be
            // measured once and compared with several runs of ours).
            for (const std::string& text : split(value == "none" ? "" : value, ',')) {
                const std::vector<std::string> parts = split(text, ':');
                if (parts.empty() ||
                    std::find(known.begin(), known.end(), parts[0]) == known.end()) {
                    args.bad_usage("unknown engine in '" + text + "'");
                }
                OurEngine engine{parts[0], {}, text};
                for (std::size_t k = 1; k < parts.size(); ++k) {
                    const std::size_t equals = parts[k].find('=');
                    char* end = nullptr;
                    const std::string number =
                        equals == std::string::npos ? "" : parts[k].substr(equals + 1);
                    const double v = std::strtod(number.c_str(), &end);
                    if (equals == 0 || number.empty() || *end != '\0' || !std::isfinite(v)) {
                        args.bad_usage("'" + parts[k] + "' in '" + text + "' is not NAME=NUMBER");
                    }
                    engine.overrides[parts[k].substr(0, equals)] = v;
                }
                try {  // unknown names and values out of range: refused before any run
                    make_optimizer(engine.algorithm, Bounds{{0.0}, {1.0}}, 1,
                                   resolve_parameters(engine.algorithm, engine.overrides, {}));
                } catch (const std::exception& error) {
                    args.bad_usage("'" + text + "': " + error.what());
                }
                o.ours.push_back(engine);
            }
        } else if (flag == "--anchors") {
            o.anchors.clear();
            for (const std::string& text : split(value == "none" ? "" : value, ',')) {
                const std::size_t colon = text.find(':');
                Anchor anchor{text.substr(0, colon),
                              colon == std::string::npos ? "default" : text.substr(colon + 1)};
                const std::vector<std::string> known{"cmaes", "xnes", "de1220", "sade"};
                if (std::find(known.begin(), known.end(), anchor.algorithm) == known.end()) {
                    args.bad_usage("unknown anchor '" + anchor.algorithm + "'");
                }
                if (anchor.population != "default" && anchor.population != "2x" &&
                    args.count("--anchors", anchor.population) < 2) {
                    args.bad_usage("an anchor's population must be at least 2");
                }
                o.anchors.push_back(anchor);
            }
        } else if (flag == "--scenarios") {
            o.shipped = value == "none" ? std::vector<std::string>{} : split(value, ',');
        } else if (flag == "--best-known") {
            o.best_known_file = value == "none" ? "" : value;
        } else if (flag == "--scenario-dir") {
            o.scenario_dirs.push_back(value);
        } else {
            return false;
        }
        return true;
    });
    if (o.budgets.empty())
        args.bad_usage("--budgets is empty");
    if (o.ours.empty() && o.anchors.empty())
        args.bad_usage("--ours and --anchors are both 'none'");
    return o;
}

std::vector<NamedScenario> load_scenarios(const Options& o) {
    std::vector<std::pair<std::string, std::string>> files;  // name, path
    for (const std::string& name : o.shipped) {
        files.emplace_back(name,
                           std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/" + name + ".yaml");
    }
    for (const std::string& dir : o.scenario_dirs) {
        if (!std::filesystem::is_directory(dir)) {
            throw Error("--scenario-dir " + dir + " is not a directory");
        }
        std::vector<std::filesystem::path> found;
        for (const auto& entry : std::filesystem::directory_iterator(dir)) {
            if (entry.path().extension() == ".yaml")
                found.push_back(entry.path());
        }
        std::sort(found.begin(), found.end());
        if (found.empty())
            throw Error("--scenario-dir " + dir + " holds no *.yaml file");
        for (const auto& path : found)
            files.emplace_back(path.stem().string(), path.string());
    }
    if (files.empty())
        throw Error("no scenario to run (--scenarios none and no --scenario-dir)");
    std::vector<NamedScenario> scenarios;
    for (const auto& [name, path] : files) {
        scenarios.push_back({name, std::make_unique<CostModel>(load_scenario(path))});
    }
    return scenarios;
}

// best_known.tsv: '#' comments and lines "scenario<TAB>cost<TAB>algorithm<TAB>seed<TAB>
// evaluations[<TAB>...]". A missing file is no gap column; a malformed line is an error.
std::map<std::string, BestKnown> read_best_known(const std::string& path) {
    std::map<std::string, BestKnown> known;
    if (path.empty())
        return known;
    std::ifstream in(path);
    if (!in) {
        std::fprintf(stderr, "bench_anchors: no best-known file %s: no gap column\n", path.c_str());
        return known;
    }
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty() || line[0] == '#')
            continue;
        const std::vector<std::string> fields = bench::split(line, '\t', bench::EmptyParts::keep);
        char* end = nullptr;
        const double cost = fields.size() >= 5 ? std::strtod(fields[1].c_str(), &end) : 0.0;
        if (fields.size() < 5 || end == fields[1].c_str() || *end != '\0' || !std::isfinite(cost)) {
            throw Error(path + ":" + std::to_string(number) +
                        ": expected scenario, cost, algorithm, seed, evaluations (tab-separated)");
        }
        known[fields[0]] = {cost, fields[2] + " seed " + fields[3] + ", " + fields[4] + " evals"};
    }
    return known;
}

std::vector<double> costs_of(const std::vector<RunOutcome>& runs) {
    std::vector<double> costs;
    for (const RunOutcome& run : runs)
        costs.push_back(run.cost);
    return costs;
}

int run_benchmark(const Options& o) {
    const std::vector<NamedScenario> scenarios = load_scenarios(o);
    const std::map<std::string, BestKnown> best_known = read_best_known(o.best_known_file);
    for (const NamedScenario& s : scenarios) {
        for (const Anchor& anchor : o.anchors) {
            const std::size_t population =
                anchor_population(anchor, static_cast<std::size_t>(s.model->dimension()));
            for (std::uint64_t budget : o.budgets) {
                if (budget <= population) {
                    throw Error("budget " + std::to_string(budget) + " does not exceed the " +
                                "population of " + anchor.label() + " (" +
                                std::to_string(population) + ")");
                }
            }
        }
    }
    const std::size_t engines = o.ours.size() + o.anchors.size();
    // results[scenario][budget][engine]: ours first, then the anchors.
    std::vector<std::vector<std::vector<std::vector<RunOutcome>>>> results(
        scenarios.size(), std::vector<std::vector<std::vector<RunOutcome>>>(
                              o.budgets.size(), std::vector<std::vector<RunOutcome>>(engines)));
    BatchRunner runner(1);
    const Clock::time_point started = Clock::now();
    const int total = static_cast<int>(scenarios.size() * o.budgets.size() * engines) * o.seeds;
    int done = 0;
    for (std::size_t s = 0; s < scenarios.size(); ++s) {
        for (std::size_t b = 0; b < o.budgets.size(); ++b) {
            for (int k = 0; k < o.seeds; ++k) {
                const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(k);
                // Seed by seed, every engine in turn, so that a noisy neighbour slows all alike.
                for (std::size_t e = 0; e < engines; ++e) {
                    const bool ours = e < o.ours.size();
                    const std::string label =
                        ours ? o.ours[e].label() : o.anchors[e - o.ours.size()].label();
                    const RunOutcome run =
                        ours ? run_ours(*scenarios[s].model, o.ours[e], seed, o.budgets[b], runner)
                             : run_anchor(*scenarios[s].model, o.anchors[e - o.ours.size()], seed,
                                          o.budgets[b]);
                    results[s][b][e].push_back(run);
                    std::fprintf(stderr,
                                 "[%4d/%d %7.0f s] %-14s %7llu evals  %-16s seed %2llu  cost "
                                 "%10.4f%s  %6.2f s%s\n",
                                 ++done, total, seconds_since(started), scenarios[s].name.c_str(),
                                 static_cast<unsigned long long>(o.budgets[b]), label.c_str(),
                                 static_cast<unsigned long long>(seed), run.cost,
                                 run.feasible ? "" : " (infeasible)", run.wall_seconds,
                                 run.restarts > 0
                                     ? ("  " + std::to_string(run.restarts) + " restart(s)").c_str()
                                     : "");
                }
            }
        }
    }

    std::printf(
        "%d seeds (%llu to %llu), one thread. Ours: the planner's parameters for each "
        "budget. Anchors (pagmo2): cmaes sigma0=0.3, force_bounds; xnes pagmo defaults "
        "(sigma0 0.5 of the bounds), force_bounds; de1220 and sade pagmo defaults; all "
        "ftol=xtol=1e-6, re-evolved when they stop early. Score: lowest cost within the "
        "first N evaluations; p: two-sided exact Wilcoxon rank-sum p-value of the row's "
        "scores against those of the anchor with the lowest median (marked *); gap: the "
        "median's distance to the scenario's best known cost (%s).\n\n",
        o.seeds, static_cast<unsigned long long>(o.first_seed),
        static_cast<unsigned long long>(o.first_seed + o.seeds - 1),
        best_known.empty() ? "none read" : o.best_known_file.c_str());
    for (std::size_t s = 0; s < scenarios.size(); ++s) {
        const auto known = best_known.find(scenarios[s].name);
        for (std::size_t b = 0; b < o.budgets.size(); ++b) {
            const auto& cell = results[s][b];
            const bool has_anchor = !o.anchors.empty();
            std::size_t best_anchor = o.ours.size();
            for (std::size_t e = o.ours.size(); e < engines; ++e) {
                if (bench::summarise_seeds(cell[e]).median_cost <
                    bench::summarise_seeds(cell[best_anchor]).median_cost) {
                    best_anchor = e;
                }
            }
            std::printf("### %s, %llu evaluations (dimension %d)\n\n", scenarios[s].name.c_str(),
                        static_cast<unsigned long long>(o.budgets[b]),
                        scenarios[s].model->dimension());
            if (known != best_known.end()) {
                std::printf("Best known cost %.4f (%s).\n\n", known->second.cost,
                            known->second.found_by.c_str());
            }
            std::printf(
                "| engine | median | best | worst | feasible | evaluations | vs best "
                "anchor: median | p | median vs best known |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
            for (std::size_t e = 0; e < engines; ++e) {
                const bool ours = e < o.ours.size();
                const bench::SeedSummary sum = bench::summarise_seeds(cell[e]);
                const std::string label = ours ? "ours " + o.ours[e].label()
                                               : "pagmo " + o.anchors[e - o.ours.size()].label() +
                                                     (e == best_anchor ? " *" : "");
                std::string evaluations = std::to_string(sum.min_evaluations);
                if (sum.max_evaluations != sum.min_evaluations) {
                    evaluations += "-" + std::to_string(sum.max_evaluations);
                }
                char comparison[64] = "";
                char p_value[32] = "";
                char gap[32] = "";
                if (ours && has_anchor) {
                    const bench::SeedSummary reference = bench::summarise_seeds(cell[best_anchor]);
                    const double difference = sum.median_cost - reference.median_cost;
                    std::snprintf(comparison, sizeof comparison, "%+.4f (%+.1f%%)", difference,
                                  100.0 * difference / reference.median_cost);
                    std::snprintf(p_value, sizeof p_value, "%.3g",
                                  rank_sum_p_value(costs_of(cell[e]), costs_of(cell[best_anchor])));
                }
                if (known != best_known.end()) {
                    std::snprintf(
                        gap, sizeof gap, "%+.2f%%",
                        100.0 * (sum.median_cost - known->second.cost) / known->second.cost);
                }
                std::printf("| %s | %.4f | %.4f | %.4f | %d/%d | %s | %s | %s | %s |\n",
                            label.c_str(), sum.median_cost, sum.best_cost, sum.worst_cost,
                            sum.feasible, o.seeds, evaluations.c_str(), comparison, p_value, gap);
            }
            std::printf("\n");
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const Options options = parse_options(argc, argv);
    try {
        return run_benchmark(options);
    } catch (const std::exception& error) {  // unreadable scenarios, budgets below a population
        std::fprintf(stderr, "bench_anchors: %s\n", error.what());
        return 2;
    }
}
