// Quality as the path gets richer (issue 16, item 5): `trajswarm plan`'s planner (plan(), the
// planner's rules and defaults, one thread) on a shipped scenario with its free_control_points
// replaced by each of --points, per engine and seed; reports per (engine, points) the median,
// best and worst final cost and the feasible runs, as markdown on stdout (progress on stderr).
// `--param NAME=VALUE` applies to every run (e.g. coarse_control_points=0: no coarse stage).
// After the table, the verdict of issue 16's line "the best median cost with more points is no
// worse than with the fewest", per engine and for the best median over the engines.
// Not a Google Benchmark program: it reports optimisation results.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"

using namespace trajswarm;

namespace {

std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty())
            out.push_back(item);
    return out;
}

[[noreturn]] void usage(const char* program, const std::string& message) {
    if (!message.empty())
        std::fprintf(stderr, "%s: %s\n", program, message.c_str());
    std::fprintf(stderr,
                 "usage: %s [--scenario NAME] [--points LIST] [--algorithms LIST] [--seeds N]\n"
                 "          [--budget N] [--param NAME=VALUE]...\n"
                 "  --scenario NAME     shipped scenario (default two_obstacles)\n"
                 "  --points LIST       free control points (default 8,16,32)\n"
                 "  --algorithms LIST   engines (default pso,cmaes)\n"
                 "  --seeds N           seeds 1..N (default 10)\n"
                 "  --budget N          max evaluations (default 20000)\n"
                 "  --param NAME=VALUE  override for every run (repeatable)\n",
                 program);
    std::exit(2);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// "no worse" compares the printed medians (4 decimals), as a reader of the table would.
double shown(double value) {
    return std::round(value * 1e4) / 1e4;
}

void print_verdict(const std::string& what, const std::vector<int>& points,
                   const std::vector<double>& medians) {
    std::printf("- %s:", what.c_str());
    for (std::size_t k = 1; k < points.size(); ++k) {
        const bool ok = shown(medians[k]) <= shown(medians[0]);
        std::printf("%s %d points %.4f vs %.4f at %d: %s (%+.1f%%)", k > 1 ? ";" : "", points[k],
                    medians[k], medians[0], points[0], ok ? "no worse" : "**worse**",
                    100.0 * (medians[k] - medians[0]) / medians[0]);
    }
    std::printf(".\n");
}

void print_verdicts(const std::vector<std::string>& algorithms, const std::vector<int>& points,
                    const std::vector<std::vector<double>>& medians) {
    if (points.size() < 2 || algorithms.empty())
        return;
    std::printf("\nMedian with more points against the median with %d:\n\n", points[0]);
    std::vector<double> best(points.size(), std::numeric_limits<double>::infinity());
    for (std::size_t a = 0; a < algorithms.size(); ++a) {
        print_verdict(algorithms[a], points, medians[a]);
        for (std::size_t k = 0; k < points.size(); ++k)
            best[k] = std::min(best[k], medians[a][k]);
    }
    if (algorithms.size() > 1)
        print_verdict("best median over the engines", points, best);
}

}  // namespace

int main(int argc, char** argv) {
    std::string scenario_name = "two_obstacles";
    std::vector<int> points{8, 16, 32};
    std::vector<std::string> algorithms{"pso", "cmaes"};
    int seeds = 10;
    std::uint64_t budget = 20000;
    AlgorithmParameters parameters;
    std::string parameter_text;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        if (flag == "--help")
            usage(argv[0], "");
        if (i + 1 >= argc)
            usage(argv[0], flag + " needs a value");
        const std::string value = argv[++i];
        try {
            if (flag == "--scenario") {
                scenario_name = value;
            } else if (flag == "--points") {
                points.clear();
                for (const std::string& p : split(value))
                    points.push_back(std::stoi(p));
            } else if (flag == "--algorithms") {
                algorithms = split(value);
            } else if (flag == "--seeds") {
                seeds = std::stoi(value);
            } else if (flag == "--budget") {
                budget = std::stoull(value);
            } else if (flag == "--param") {
                const std::size_t eq = value.find('=');
                if (eq == std::string::npos)
                    usage(argv[0], "--param needs NAME=VALUE");
                parameters[value.substr(0, eq)] = std::stod(value.substr(eq + 1));
                parameter_text += " --param " + value;
            } else {
                usage(argv[0], "unknown option " + flag);
            }
        } catch (const std::logic_error&) {
            usage(argv[0], "bad value for " + flag + ": " + value);
        }
    }
    try {
        const Scenario base = load_scenario(std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/" +
                                            scenario_name + ".yaml");
        std::printf("## %s, %llu evaluations, seeds 1..%d%s\n\n", scenario_name.c_str(),
                    static_cast<unsigned long long>(budget), seeds, parameter_text.c_str());
        std::printf(
            "| engine | free control points | dimension | median | best | worst | feasible |\n");
        std::printf("|---|---|---|---|---|---|---|\n");
        // medians[a][k]: engine a, points[k].
        std::vector<std::vector<double>> medians(algorithms.size());
        for (std::size_t a = 0; a < algorithms.size(); ++a) {
            const std::string& algorithm = algorithms[a];
            for (int p : points) {
                Scenario scenario = base;
                scenario.path.free_control_points = p;
                const CostModel model(scenario);
                std::vector<double> costs;
                int feasible = 0;
                for (int seed = 1; seed <= seeds; ++seed) {
                    PlanOptions options;
                    options.algorithm = algorithm;
                    options.seed = static_cast<std::uint64_t>(seed);
                    options.parameters = parameters;
                    options.budget.max_evaluations = budget;
                    const PlanResult result = plan(model, options);
                    costs.push_back(result.cost.total);
                    feasible += result.cost.feasible ? 1 : 0;
                    std::fprintf(stderr, "%-6s %2d points seed %2d  cost %9.4f%s  %.1f s\n",
                                 algorithm.c_str(), p, seed, result.cost.total,
                                 result.cost.feasible ? "" : " (infeasible)", result.wall_seconds);
                }
                medians[a].push_back(median(costs));
                std::printf("| %s | %d | %d | %.4f | %.4f | %.4f | %d/%d |\n", algorithm.c_str(), p,
                            model.dimension(), medians[a].back(),
                            *std::min_element(costs.begin(), costs.end()),
                            *std::max_element(costs.begin(), costs.end()), feasible, seeds);
                std::fflush(stdout);
            }
        }
        print_verdicts(algorithms, points, medians);
    } catch (const Error& e) {
        std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
        return 2;
    }
    return 0;
}
