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
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cancel_token_store.hpp"
#include "cli_common.hpp"
#include "cpu_affinity.hpp"
#include "plan_client.hpp"
#include "protocol/cancel_token.hpp"
#include "protocol/wire.hpp"
#include "result_files.hpp"
#include "support/shutdown_signal.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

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
    double max_wall_seconds = 0.0;  // the optimisation's wall-time budget; 0: none
    double timeout = 0.0;           // s, the whole command (DDS: waits too); 0: none
    // Distributed mode only.
    DdsOptions dds;
    std::string request_id;                                    // empty: a fresh one
    double coordinator_wait = kDefaultCoordinatorWaitSeconds;  // 0: for ever
    double worker_wait = kDefaultWorkerWaitSeconds;            // 0: for ever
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
    // Empty: the scenario's `algorithm:` decides, once it is read (with_scenario_algorithm).
    const std::vector<std::string> algorithms = available_algorithms();
    if (!a.algorithm.empty() &&
        std::find(algorithms.begin(), algorithms.end(), a.algorithm) == algorithms.end()) {
        throw UsageError("--algorithm: unknown algorithm '" + a.algorithm +
                         "' (known: " + available_algorithm_list() + ")");
    }
    o.algorithm = a.algorithm;
    o.seed = parse_count(a.seed, "--seed", 0);
    if (a.threads.empty()) {
        o.threads = std::max<std::size_t>(1, allowed_cpus().size());  // taskset, cpusets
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
    if (!(a.max_wall_seconds >= 0.0) || !std::isfinite(a.max_wall_seconds)) {
        throw UsageError(
            "--max-wall-seconds: must be a finite number of seconds >= 0 (0: no "
            "limit)");
    }
    o.budget.max_wall_seconds = a.max_wall_seconds;
    if (!(a.timeout >= 0.0) || !std::isfinite(a.timeout)) {
        throw UsageError("--timeout: must be a finite number of seconds >= 0 (0: none)");
    }
    return request;
}

// The engine: --algorithm if given, else the scenario's `algorithm:` key. Before anything is
// planned or sent, so over DDS the request carries the resolved name (PlanRequest.algorithm).
PlanOptions with_scenario_algorithm(PlanOptions options, const Scenario& scenario,
                                    const std::string& scenario_file) {
    try {
        options.algorithm = choose_algorithm(options.algorithm, scenario.algorithm);
    } catch (const Error& e) {
        throw UsageError("--algorithm: scenario '" + scenario_file + "': " + e.what() +
                         (scenario.algorithm.empty() && options.algorithm.empty()
                              ? "; give --algorithm or add `algorithm: NAME` to the scenario"
                              : ""));
    }
    return options;
}

// A carriage-return line on a terminal; otherwise a log line every few seconds. The last
// iteration's line is always shown at the end, with the best cost in full (17 digits): what was
// reported last is what result.json holds.
class ProgressReporter {
  public:
    ProgressReporter() : terminal_(isatty(STDERR_FILENO) != 0) {}

    void report(const RunProgress& p) {
        last_ = p;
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
        if (last_) {
            spdlog::info("plan: last iteration {}: best {:.17g} after {} evaluations",
                         last_->iteration, last_->best_cost, last_->evaluations);
        }
    }

  private:
    bool terminal_;
    bool line_open_ = false;
    double last_report_ = 0.0;
    std::optional<RunProgress> last_;
};

// What result.json's stop_reason says and the exit status it gives: the optimiser's own reason,
// or why the run was stopped before its budget (the best so far is written all the same).
struct StopOutcome {
    std::string stop_reason;  // empty: to_string(result.stop_reason)
    bool early = false;       // exit kStoppedEarlyExitCode
};

// The three files and the one-line JSON summary on stdout: the same for both modes. Returns the
// exit status: 0 when the exported trajectory is feasible, kInfeasibleExitCode otherwise.
int write_outputs(const Scenario& scenario, const CostModel& model, const PlanRequest& request,
                  const PlanResult& result, const std::string& request_id,
                  const StopOutcome& stop = StopOutcome{}) {
    const std::string stop_reason =
        stop.stop_reason.empty() ? std::string(to_string(result.stop_reason)) : stop.stop_reason;
    const ExportedTrajectory trajectory = export_trajectory(model, result.x);
    spdlog::info(
        "plan: dense re-check on {} samples: min clearance {:.6g} m, {}; {} rows at {} Hz "
        "over {:.4f} s (time scale {:.6f})",
        trajectory.dense.samples, trajectory.dense.certified_min_clearance,
        trajectory.dense.all_reachable ? "all reachable" : "NOT all reachable",
        trajectory.rows.size(), trajectory.rate_hz, trajectory.duration, trajectory.time_scale);
    write_result_files(request.out, scenario, request.scenario_file, result, trajectory,
                       stop_reason);
    for (const std::string& warning : scenario.warnings)
        spdlog::warn("plan: {}", warning);
    for (const std::string& warning : trajectory.warnings)
        spdlog::warn("plan: {}", warning);
    const TrajectoryVerdict& verdict = trajectory.verdict;
    if (verdict.feasible) {
        spdlog::info(
            "plan: feasible: {} rows within every limit, every imposed pose met, "
            "clearance {:.4g} m at rows and between them; time {:.4f} s = {:.4f} x the "
            "cost's",
            trajectory.rows.size(), verdict.min_swept_clearance, trajectory.duration,
            trajectory.time_ratio());
    } else {
        spdlog::error("plan: NOT feasible: {}", verdict.reasons.front());
        for (std::size_t i = 1; i < verdict.reasons.size(); ++i)
            spdlog::error("plan: also: {}", verdict.reasons[i]);
    }

    nlohmann::ordered_json summary;
    summary["scenario"] = scenario.name;
    summary["algorithm"] = result.run.algorithm;
    summary["seed"] = result.run.seed;
    summary["feasible"] = verdict.feasible;
    summary["stop_reason"] = stop_reason;
    summary["cost"] = result.cost.total;
    const double certified = trajectory.dense.certified_min_clearance;
    summary["certified_min_clearance_m"] =
        std::isfinite(certified) ? nlohmann::ordered_json(certified) : nlohmann::ordered_json();
    summary["evaluations"] = result.evaluations;
    summary["wall_seconds"] = result.wall_seconds;
    summary["out"] = request.out;
    if (!request_id.empty()) {
        summary["request_id"] = request_id;
    }
    std::cout << summary.dump() << "\n";
    if (stop.early) {
        spdlog::warn("plan: stopped early ({}); the best so far is written to '{}'", stop_reason,
                     request.out);
        return kStoppedEarlyExitCode;
    }
    return verdict.feasible ? 0 : kInfeasibleExitCode;
}

int run_in_process(const PlanRequest& request, const PlanArguments& a) {
    // Before the evaluation threads start (they inherit the blocked signals): SIGINT/SIGTERM stop
    // the run after the current iteration, and the best so far is written.
    coordinator::ShutdownSignal shutdown;
    const Scenario scenario = load_scenario(request.scenario_file, robot_search_path());
    PlanOptions o = with_scenario_algorithm(request.options, scenario, request.scenario_file);
    prepare_output_directory(request.out);
    const CostModel model(scenario);
    spdlog::info("plan: scenario '{}', {} seed {}, {} thread(s), at most {} evaluations{}{}",
                 scenario.name, o.algorithm, o.seed, o.threads, o.budget.max_evaluations,
                 o.budget.stall_iterations > 0
                     ? ", stop after " + std::to_string(o.budget.stall_iterations) +
                           " iterations without improvement"
                     : std::string(),
                 o.budget.max_wall_seconds > 0
                     ? fmt::format(", at most {:g} s", o.budget.max_wall_seconds)
                     : std::string());

    std::atomic<bool> stop{false};
    StopOutcome outcome;
    o.stop = &stop;
    const auto started = std::chrono::steady_clock::now();
    ProgressReporter reporter;
    const PlanResult result = plan(model, o, [&](const RunProgress& p) {
        reporter.report(p);
        if (stop.load())
            return;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        if (shutdown.requested()) {
            outcome.stop_reason = "interrupted";
            stop.store(true);
        } else if (a.timeout > 0 && elapsed > a.timeout) {
            outcome.stop_reason = "timeout";
            stop.store(true);
        }
    });
    reporter.finish();
    if (result.stop_reason == StopReason::max_wall_seconds) {
        outcome.stop_reason = "max_wall_seconds";
    }
    outcome.early = !outcome.stop_reason.empty();
    if (shutdown.signal_number() != 0) {
        spdlog::warn("plan: signal {} received", shutdown.signal_number());
    }
    spdlog::info(
        "plan: {} after {} evaluations in {:.2f} s: cost {:.6g}; exporting",
        outcome.stop_reason.empty() ? to_string(result.stop_reason) : outcome.stop_reason.c_str(),
        result.evaluations, result.wall_seconds, result.cost.total);
    if (result.x.empty()) {
        spdlog::error("plan: stopped before any candidate was evaluated; nothing to write");
        return 1;
    }
    return write_outputs(scenario, model, request, result, "", outcome);
}

// Submits the request to a coordinator over DDS, follows it, and writes the same outputs as the
// in-process mode from the final status (docs/protocol.md, "Clients").
int run_distributed(const PlanRequest& request, const PlanArguments& a) {
    coordinator::ShutdownSignal shutdown;  // before DDS starts its threads: SIGINT cancels
    if (!a.threads.empty()) {
        throw UsageError("--threads: only with --in-process (each worker has its own --threads)");
    }
    if (a.no_initial_guess) {
        throw UsageError("--no-initial-guess: only with --in-process");
    }
    if (!(a.coordinator_wait >= 0.0) || !std::isfinite(a.coordinator_wait)) {
        throw UsageError("--coordinator-wait: must be finite seconds >= 0 (0: for ever)");
    }
    if (!(a.worker_wait >= 0.0) || !std::isfinite(a.worker_wait)) {
        throw UsageError("--worker-wait: must be finite seconds >= 0 (0: for ever)");
    }
    dds_settings(a.dds);  // a bad --domain fails before anything is read
    // The coordinator validates the same way; checking first fails fast on a local typo.
    const ScenarioSources sources =
        read_scenario_sources(request.scenario_file, robot_search_path());
    const Scenario scenario = build_scenario(sources);
    const PlanOptions o = with_scenario_algorithm(request.options, scenario, request.scenario_file);
    prepare_output_directory(request.out);
    const CostModel model(scenario);

    coordinator::PlanRequestData data;
    data.request_id = a.request_id.empty() ? fresh_id("plan") : a.request_id;
    data.client_id = fresh_id("client");
    data.scenario_yaml = sources.yaml;
    data.robot_urdf = sources.urdf_xml;
    data.acceleration_limits = sources.acceleration_limits;
    data.torque_limits = sources.torque_limits;
    coordinator::set_run_request(data, o);  // the run in the wire's conventions
    // Only this participant, or whoever holds the token, may cancel the request: `trajswarm
    // cancel` finds it in the token directory while the request runs.
    const std::string cancel_token = coordinator::make_cancel_token();
    data.cancel_token_digest = coordinator::cancel_token_digest(cancel_token);
    struct TokenFile {
        std::string request_id;
        bool stored = false;
        ~TokenFile() {
            if (stored)
                remove_cancel_token(request_id);
        }
    } token_file{data.request_id};
    try {
        store_cancel_token(data.request_id, cancel_token);
        token_file.stored = true;
    } catch (const std::exception& e) {
        spdlog::warn(
            "plan: {}; `trajswarm cancel {}` will not be able to cancel this request "
            "(Ctrl-C here still does)",
            e.what(), data.request_id);
    }
    // First, and not only in the log: the id that `watch --request` and `cancel` take.
    std::fprintf(stderr,
                 "request id: %s  (follow: trajswarm watch --request %s; stop: trajswarm cancel "
                 "%s; domain %d)\n",
                 data.request_id.c_str(), data.request_id.c_str(), data.request_id.c_str(),
                 a.dds.domain);
    std::fflush(stderr);
    spdlog::info("plan: scenario '{}', {} seed {}, at most {} evaluations, request '{}'",
                 scenario.name, o.algorithm, o.seed, o.budget.max_evaluations, data.request_id);

    SubmitOptions submit;
    submit.dds = a.dds;
    submit.timeout_seconds = a.timeout;
    submit.coordinator_wait_seconds = a.coordinator_wait;
    submit.worker_wait_seconds = a.worker_wait;
    const SubmitOutcome outcome = submit_and_wait(data, submit, shutdown.flag());
    const trajswarm_idl::PlanStatus& status = outcome.status;
    const std::string state = coordinator::state_name(status.state());
    if (status.state() == trajswarm_idl::REJECTED) {
        spdlog::error("plan: request '{}' rejected: {}", data.request_id, status.reason());
        return kUsageExitCode;
    }
    StopOutcome stop;
    switch (outcome.client_stop) {
        case ClientStop::interrupted:
            stop.stop_reason = "interrupted";
            break;
        case ClientStop::timeout:
            stop.stop_reason = "timeout";
            break;
        case ClientStop::no_workers:
            stop.stop_reason = "no_workers";
            break;
        case ClientStop::no_coordinator:
        case ClientStop::coordinator_silent:
            break;
        case ClientStop::none:
            if (status.state() == trajswarm_idl::CANCELLED)
                stop.stop_reason = "cancelled";  // by another client (`trajswarm cancel`)
            break;
    }
    const bool has_decision = status.has_summary() && !status.summary().decision().empty();
    if (outcome.client_stop == ClientStop::coordinator_silent) {
        spdlog::error(
            "plan: request '{}': {}; nothing written (the coordinator's checkpoint keeps the "
            "request: a restarted coordinator resumes it, `trajswarm watch` follows it)",
            data.request_id, status.reason());
        return 1;
    }
    if (!has_decision && outcome.cancel_unanswered) {
        spdlog::error(
            "plan: request '{}': the coordinator did not confirm the cancel within 10 s; "
            "nothing written (a coordinator that stopped keeps the request checkpointed)",
            data.request_id);
        return 1;
    }
    if (!has_decision) {
        if (outcome.client_stop == ClientStop::no_coordinator ||
            outcome.client_stop == ClientStop::no_workers ||
            outcome.client_stop == ClientStop::timeout) {
            spdlog::error("plan: request '{}': {}; nothing was evaluated, nothing written",
                          data.request_id,
                          outcome.client_stop == ClientStop::no_workers
                              ? "no worker joined within --worker-wait (is a worker running on "
                                "domain " +
                                    std::to_string(a.dds.domain) + "?)"
                              : status.reason());
            return kNothingToPlanWithExitCode;
        }
        spdlog::error("plan: request '{}' {}: {}; nothing was evaluated, nothing written",
                      data.request_id, state, status.reason());
        return 1;
    }
    PlanResult result;
    try {
        result = plan_result_from_status(model, data, status);
    } catch (const Error& e) {
        spdlog::error("plan: request '{}': {}", data.request_id, e.what());
        return 1;
    }
    if (result.stop_reason == StopReason::max_wall_seconds) {
        stop.stop_reason = "max_wall_seconds";
    }
    if (status.state() == trajswarm_idl::FAILED && stop.stop_reason.empty()) {
        stop.stop_reason = "failed";
    }
    stop.early = !stop.stop_reason.empty();
    spdlog::info("plan: last best {:.17g} after {} evaluations", result.best_cost,
                 result.evaluations);
    spdlog::info(
        "plan: {} after {} evaluations in {:.2f} s on {} worker thread(s): cost {:.6g}; exporting",
        stop.stop_reason.empty() ? to_string(result.stop_reason) : stop.stop_reason.c_str(),
        result.evaluations, result.wall_seconds, result.threads, result.cost.total);
    const int written = write_outputs(scenario, model, request, result, data.request_id, stop);
    if (status.state() == trajswarm_idl::FAILED && outcome.client_stop == ClientStop::none) {
        spdlog::error("plan: request '{}' FAILED: {} (the best so far is written)", data.request_id,
                      status.reason());
        return 1;
    }
    return written;
}

int run_plan(const PlanArguments& arguments) {
    const PlanRequest request = parse_request(arguments);
    if (arguments.in_process) {
        return run_in_process(request, arguments);
    }
    return run_distributed(request, arguments);
}

}  // namespace

void add_plan_command(CLI::App& app, std::function<int()>& action) {
    auto a = std::make_shared<PlanArguments>();
    CLI::App* sub = app.add_subcommand("plan", "optimise a trajectory for a scenario");
    sub->add_flag("--in-process", a->in_process,
                  "evaluate the candidates on local threads (default: submit the request to a "
                  "coordinator over DDS)");
    sub->add_option("--scenario", a->scenario, "scenario YAML file")->required();
    sub->add_option("--algorithm", a->algorithm,
                    "optimisation engine, one of: " + available_algorithm_list() +
                        " (default: the scenario's `algorithm:` key; parameters: --param, "
                        "docs/algorithms.md)");
    sub->add_option("--seed", a->seed, "random seed (non-negative integer)")->required();
    sub->add_option("--threads", a->threads,
                    "evaluation threads (default: one per CPU this process may run on)");
    sub->add_option("--max-evaluations", a->max_evaluations, "evaluation budget, never exceeded")
        ->capture_default_str();
    sub->add_option("--stall-iterations", a->stall_iterations,
                    "stop after this many iterations without improvement (0: never)")
        ->capture_default_str();
    sub->add_option("--param", a->parameters,
                    "algorithm parameter override NAME=VALUE (repeatable; see docs/algorithms.md)");
    sub->add_option("--out", a->out, "output directory (created if needed)")->capture_default_str();
    sub->add_flag("--no-initial-guess", a->no_initial_guess,
                  "do not seed the algorithm with the path model's initial guess (--in-process)");
    sub->add_option("--max-wall-seconds", a->max_wall_seconds,
                    "stop the optimisation after this many seconds of running (0: no limit); "
                    "the best so far is written, exit status 4")
        ->capture_default_str();
    sub->add_option("--timeout", a->timeout,
                    "stop after this many seconds in all (DDS mode: waits included, and the "
                    "request is cancelled); the best so far is written, exit status 4 (0: none)")
        ->capture_default_str();
    sub->add_option("--request-id", a->request_id,
                    "DDS mode: the request id (default: a fresh one, printed first)");
    sub->add_option("--coordinator-wait", a->coordinator_wait,
                    "DDS mode: give up (exit status 5) when no coordinator has answered after "
                    "this many seconds, or (exit status 1) when the one that answered has been "
                    "silent that long (0: wait for ever)")
        ->capture_default_str();
    sub->add_option("--worker-wait", a->worker_wait,
                    "DDS mode: cancel (exit status 5, or 4 once something was evaluated) when the "
                    "request has waited this many seconds for a worker (0: wait for ever)")
        ->capture_default_str();
    add_dds_options(*sub, a->dds);
    sub->callback([a, &action] { action = [a] { return run_plan(*a); }; });
}

}  // namespace trajswarm::cli
