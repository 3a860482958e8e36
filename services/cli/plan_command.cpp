#include "plan_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <thread>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "result_files.hpp"
#include "trajswarm/error.hpp"
#include "trajswarm/planner.hpp"
#include "trajswarm/scenario.hpp"
#include "trajswarm/trajectory_export.hpp"

namespace trajswarm::cli {
namespace {

// As typed on the command line; numbers stay text so that their errors name the option.
struct PlanArguments {
    bool in_process = false;
    std::string scenario;
    std::string algorithm;
    std::string seed;
    std::string threads;
    std::string max_evaluations = std::to_string(kDefaultPlanEvaluations);
    std::string stall_iterations = "0";
    std::vector<std::string> parameters;
    std::string out = ".";
    bool no_initial_guess = false;
};

// What both modes run: validated options, independent of where the candidates are evaluated.
struct PlanRequest {
    std::string scenario_file;
    std::string out;
    PlanOptions options;
};

// A non-negative decimal integer (no sign, no spaces, fits in 64 bits), at least `minimum`.
std::uint64_t parse_count(const std::string& text, const std::string& what, std::uint64_t minimum) {
    const bool digits = !text.empty() && std::all_of(text.begin(), text.end(),
                                                     [](char c) { return c >= '0' && c <= '9'; });
    if (!digits) {
        throw UsageError(what + ": '" + text + "' is not a non-negative integer");
    }
    errno = 0;
    const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
    if (errno == ERANGE) {
        throw UsageError(what + ": '" + text + "' is too large");
    }
    if (value < minimum) {
        throw UsageError(what + ": must be at least " + std::to_string(minimum) + ", got " + text);
    }
    return value;
}

// NAME=VALUE with a finite number.
std::pair<std::string, double> parse_parameter(const std::string& text) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos || equals == 0) {
        throw UsageError("--param: expected NAME=VALUE, got '" + text + "'");
    }
    const std::string name = text.substr(0, equals);
    const std::vector<double> value =
        parse_number_list(text.substr(equals + 1), 1, "--param " + name);
    return {name, value[0]};
}

PlanRequest parse_request(const PlanArguments& a) {
    PlanRequest request;
    request.scenario_file = a.scenario;
    request.out = a.out;
    PlanOptions& o = request.options;
    const std::vector<std::string> algorithms = available_algorithms();
    if (std::find(algorithms.begin(), algorithms.end(), a.algorithm) == algorithms.end()) {
        std::string known;
        for (const std::string& name : algorithms) {
            known += (known.empty() ? "" : ", ") + name;
        }
        throw UsageError("--algorithm: unknown algorithm '" + a.algorithm + "' (known: " + known +
                         ")");
    }
    o.algorithm = a.algorithm;
    o.seed = parse_count(a.seed, "--seed", 0);
    if (a.threads.empty()) {
        o.threads = std::max(1u, std::thread::hardware_concurrency());
    } else {
        o.threads = static_cast<std::size_t>(parse_count(a.threads, "--threads", 1));
        if (o.threads > 1024) {
            throw UsageError("--threads: at most 1024, got " + a.threads);
        }
    }
    o.budget = default_plan_budget();
    o.budget.max_evaluations = parse_count(a.max_evaluations, "--max-evaluations", 1);
    o.budget.stall_iterations = parse_count(a.stall_iterations, "--stall-iterations", 0);
    for (const std::string& text : a.parameters) {
        const auto [name, value] = parse_parameter(text);
        o.parameters[name] = value;
    }
    o.use_initial_guess = !a.no_initial_guess;
    return request;
}

// A carriage-return line on a terminal; otherwise a log line every few seconds.
class ProgressReporter {
  public:
    ProgressReporter() : terminal_(isatty(STDERR_FILENO) != 0) {}

    void report(const RunProgress& p) {
        const double interval = terminal_ ? 0.1 : 5.0;
        if (p.elapsed_seconds - last_report_ < interval) {
            return;
        }
        last_report_ = p.elapsed_seconds;
        if (terminal_) {
            std::fprintf(stderr,
                         "\riteration %6llu  best %-12.6g  %8.0f eval/s  %8llu evaluations ",
                         static_cast<unsigned long long>(p.iteration), p.best_cost,
                         p.evaluations_per_second, static_cast<unsigned long long>(p.evaluations));
            std::fflush(stderr);
            line_open_ = true;
        } else {
            spdlog::info("iteration {}  best {:.6g}  {:.0f} eval/s  {} evaluations", p.iteration,
                         p.best_cost, p.evaluations_per_second, p.evaluations);
        }
    }

    void finish() {
        if (line_open_) {
            std::fputc('\n', stderr);
            line_open_ = false;
        }
    }

  private:
    bool terminal_;
    bool line_open_ = false;
    double last_report_ = 0.0;
};

int run_in_process(const PlanRequest& request) {
    const Scenario scenario = load_scenario(request.scenario_file);
    prepare_output_directory(request.out);
    const CostModel model(scenario);
    const PlanOptions& o = request.options;
    spdlog::info("plan: scenario '{}', {} seed {}, {} thread(s), at most {} evaluations{}",
                 scenario.name, o.algorithm, o.seed, o.threads, o.budget.max_evaluations,
                 o.budget.stall_iterations > 0
                     ? ", stop after " + std::to_string(o.budget.stall_iterations) +
                           " iterations without improvement"
                     : std::string());

    ProgressReporter reporter;
    const PlanResult result =
        plan(model, o, [&reporter](const RunProgress& p) { reporter.report(p); });
    reporter.finish();
    spdlog::info("plan: {} after {} evaluations in {:.2f} s: cost {:.6g}, {}",
                 to_string(result.stop_reason), result.evaluations, result.wall_seconds,
                 result.cost.total, result.cost.feasible ? "feasible" : "NOT feasible");

    const ExportedTrajectory trajectory = export_trajectory(model, result.x);
    spdlog::info(
        "plan: dense re-check on {} samples: min clearance {:.6g} m, {}; {} rows at {} Hz "
        "over {:.4f} s (time scale {:.6f})",
        trajectory.dense.samples, trajectory.dense.certified_min_clearance,
        trajectory.dense.all_reachable ? "all reachable" : "NOT all reachable",
        trajectory.rows.size(), trajectory.rate_hz, trajectory.duration, trajectory.time_scale);
    write_result_files(request.out, scenario, request.scenario_file, result, trajectory);

    nlohmann::ordered_json summary;
    summary["scenario"] = scenario.name;
    summary["algorithm"] = result.algorithm;
    summary["seed"] = result.seed;
    summary["feasible"] = result.cost.feasible;
    summary["cost"] = result.cost.total;
    const double certified = trajectory.dense.certified_min_clearance;
    summary["certified_min_clearance_m"] =
        std::isfinite(certified) ? nlohmann::ordered_json(certified) : nlohmann::ordered_json();
    summary["evaluations"] = result.evaluations;
    summary["wall_seconds"] = result.wall_seconds;
    summary["out"] = request.out;
    std::cout << summary.dump() << "\n";
    return 0;
}

int run_plan(const PlanArguments& arguments) {
    const PlanRequest request = parse_request(arguments);
    if (arguments.in_process) {
        return run_in_process(request);
    }
    throw UsageError(
        "plan: the distributed (DDS) mode is not available in this build yet; run with "
        "--in-process to evaluate the candidates on local threads");
}

}  // namespace

void add_plan_command(CLI::App& app, std::function<int()>& action) {
    auto a = std::make_shared<PlanArguments>();
    CLI::App* sub = app.add_subcommand("plan", "optimise a trajectory for a scenario");
    sub->add_flag("--in-process", a->in_process,
                  "evaluate the candidates on local threads (the only mode in this build)");
    sub->add_option("--scenario", a->scenario, "scenario YAML file")->required();
    sub->add_option("--algorithm", a->algorithm, "ga, pso or sa")->required();
    sub->add_option("--seed", a->seed, "random seed (non-negative integer)")->required();
    sub->add_option("--threads", a->threads,
                    "evaluation threads (default: the machine's hardware threads)");
    sub->add_option("--max-evaluations", a->max_evaluations, "evaluation budget, never exceeded")
        ->capture_default_str();
    sub->add_option("--stall-iterations", a->stall_iterations,
                    "stop after this many iterations without improvement (0: never)")
        ->capture_default_str();
    sub->add_option("--param", a->parameters,
                    "algorithm parameter override NAME=VALUE (repeatable; see docs/algorithms.md)");
    sub->add_option("--out", a->out, "output directory (created if needed)")->capture_default_str();
    sub->add_flag("--no-initial-guess", a->no_initial_guess,
                  "do not seed the algorithm with the path model's initial guess");
    sub->callback([a, &action] { action = [a] { return run_plan(*a); }; });
}

}  // namespace trajswarm::cli
