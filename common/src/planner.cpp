#include "trajswarm/planner.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "trajswarm/error.hpp"

namespace trajswarm {

Bounds search_bounds(const PathModel& path) {
    Bounds bounds;
    const Eigen::VectorXd& lower = path.lower_bounds();
    const Eigen::VectorXd& upper = path.upper_bounds();
    bounds.lower.assign(lower.data(), lower.data() + lower.size());
    bounds.upper.assign(upper.data(), upper.data() + upper.size());
    return bounds;
}

AlgorithmParameters planner_defaults(const std::string& algorithm) {
    AlgorithmParameters parameters = default_parameters(algorithm);
    if (algorithm == "ga") {
        // Tournaments of 3 instead of 2. With 2, the population can settle in a basin where the
        // path crosses an obstacle (two_obstacles: seed 4 of 1..20 ends infeasible); with 3 all
        // of seeds 1..50 end feasible and the median cost is lower on every shipped scenario.
        // Measurements in docs/algorithms.md.
        parameters["tournament_size"] = 3;
    }
    return parameters;
}

AlgorithmParameters resolve_parameters(const std::string& algorithm,
                                       const AlgorithmParameters& overrides, const Budget& budget) {
    AlgorithmParameters parameters = planner_defaults(algorithm);
    for (const auto& [name, value] : overrides) {
        parameters[name] = value;  // unknown names are rejected by make_optimizer
    }
    if (algorithm == "pso" && overrides.count("max_iterations") == 0) {
        const double swarm = parameters.at("swarm_size");
        double iterations = parameters.at("max_iterations");
        if (budget.max_evaluations > 0 && std::isfinite(swarm) && swarm >= 1) {
            iterations = std::floor(static_cast<double>(budget.max_evaluations) / swarm);
        }
        if (budget.max_iterations > 0) {
            iterations = budget.max_evaluations > 0
                             ? std::min(iterations, static_cast<double>(budget.max_iterations))
                             : static_cast<double>(budget.max_iterations);
        }
        parameters["max_iterations"] = std::max(1.0, iterations);
    }
    if (algorithm == "sa" && overrides.count("cooling") == 0) {
        // The engine cools once per neighbour iteration, so a fixed factor ends hot on a short
        // budget (16 neighbours, 9,901 evaluations: 0.99^619 = 2e-3 of T0, about the penalties'
        // scale, docs/algorithms.md). Cool so that T reaches this fraction of T0 as the budget
        // runs out: the first iteration evaluates the start point alone, each later one
        // `neighbours` points.
        constexpr double kFinalTemperatureRatio = 1e-6;
        const double neighbours = parameters.at("neighbours");
        double iterations = 0.0;  // neighbour iterations the budget allows; 0 = unknown
        if (budget.max_evaluations > 0 && std::isfinite(neighbours) && neighbours >= 1) {
            iterations = std::floor(static_cast<double>(budget.max_evaluations - 1) / neighbours);
        }
        if (budget.max_iterations > 0) {
            const double allowed = static_cast<double>(budget.max_iterations - 1);
            iterations = budget.max_evaluations > 0 ? std::min(iterations, allowed) : allowed;
        }
        if (iterations >= 1) {
            parameters["cooling"] = portable_pow(kFinalTemperatureRatio, 1.0 / iterations);
        }
    }
    return parameters;
}

CostModelEvaluator::CostModelEvaluator(const CostModel& model,
                                       std::vector<std::vector<double>>* feasible_log,
                                       const std::atomic<bool>* logging)
    : model_(model), workspace_(model), feasible_log_(feasible_log), logging_(logging) {}

double CostModelEvaluator::evaluate(const std::vector<double>& x) {
    if (static_cast<int>(x.size()) != model_.dimension()) {
        throw Error("evaluator: candidate has " + std::to_string(x.size()) +
                    " coordinates, the model expects " + std::to_string(model_.dimension()));
    }
    last_ = trajswarm::evaluate(model_, x.data(), workspace_);
    // Only until the first feasible candidate is identified, so at most one batch's worth.
    if (last_.feasible && feasible_log_ != nullptr && logging_ != nullptr &&
        logging_->load(std::memory_order_relaxed)) {
        feasible_log_->push_back(x);
    }
    return last_.total;
}

namespace {

// Follows the run between iterations (on the calling thread, after each tell): looks at the
// batch the engine will evaluate next (ask() hands out the same pending batch again until it is
// told), to keep the evaluation count within the budget and to locate the first feasible
// candidate in candidate-id order.
class RunMonitor {
  public:
    RunMonitor(Optimizer& optimizer, std::uint64_t max_evaluations, std::size_t threads)
        : optimizer_(optimizer), max_evaluations_(max_evaluations), logs_(threads) {
        logging_.store(true);
    }

    // Called before the run and after every iteration.
    void before_next_batch() {
        if (!logging_.load() && max_evaluations_ == 0) {
            return;
        }
        evaluations_before_batch_ = optimizer_.evaluations();
        batch_ = optimizer_.ask();
        if (max_evaluations_ > 0 && evaluations_before_batch_ + batch_.size() > max_evaluations_) {
            budget_stop_.store(true);
        }
    }

    // Called after every completed iteration, before before_next_batch().
    void after_batch() {
        if (!logging_.load()) {
            return;
        }
        std::size_t first = batch_.size();
        for (const auto& log : logs_) {
            for (const std::vector<double>& x : log) {
                for (std::size_t i = 0; i < first; ++i) {
                    if (batch_[i].x == x) {
                        first = i;
                        break;
                    }
                }
            }
        }
        if (first < batch_.size()) {
            first_feasible_ = static_cast<std::int64_t>(evaluations_before_batch_ + first + 1);
            logging_.store(false);
            batch_.clear();
        }
        for (auto& log : logs_) {
            log.clear();
        }
    }

    std::unique_ptr<CandidateEvaluator> make_evaluator(const CostModel& model) {
        // The runner calls the factory once per thread, on the calling thread.
        std::vector<std::vector<double>>* log =
            next_log_ < logs_.size() ? &logs_[next_log_++] : nullptr;
        return std::make_unique<CostModelEvaluator>(model, log, &logging_);
    }

    std::atomic<bool>* budget_stop() { return &budget_stop_; }
    bool budget_stopped() const { return budget_stop_.load(); }
    std::int64_t first_feasible() const { return first_feasible_; }
    std::size_t pending_batch_size() const { return batch_.size(); }

  private:
    Optimizer& optimizer_;
    std::uint64_t max_evaluations_;
    std::vector<std::vector<std::vector<double>>> logs_;  // one per evaluator
    std::size_t next_log_ = 0;
    std::atomic<bool> logging_{false};
    std::atomic<bool> budget_stop_{false};
    std::vector<Candidate> batch_;
    std::uint64_t evaluations_before_batch_ = 0;
    std::int64_t first_feasible_ = -1;
};

bool has_stop_rule(const Budget& budget) {
    return budget.max_evaluations > 0 || budget.max_iterations > 0 ||
           (budget.max_wall_seconds > 0 && std::isfinite(budget.max_wall_seconds)) ||
           budget.stall_iterations > 0;
}

}  // namespace

PlanResult plan(const CostModel& model, const PlanOptions& options,
                const ProgressCallback& progress) {
    validate_budget(options.budget);
    if (!has_stop_rule(options.budget)) {
        throw Error(
            "plan: the budget sets no limit (max_evaluations, max_iterations, "
            "max_wall_seconds or stall_iterations)");
    }
    if (options.threads < 1) {
        throw Error("plan: thread count must be at least 1");
    }
    const AlgorithmParameters parameters =
        resolve_parameters(options.algorithm, options.parameters, options.budget);
    std::unique_ptr<Optimizer> optimizer =
        make_optimizer(options.algorithm, search_bounds(model.path()), options.seed, parameters);
    if (options.use_initial_guess) {
        const Eigen::VectorXd guess = model.path().initial_guess();
        optimizer->set_initial_guess({guess.data(), guess.data() + guess.size()});
    }

    BatchRunner runner(options.threads);
    RunMonitor monitor(*optimizer, options.budget.max_evaluations, runner.thread_count());
    monitor.before_next_batch();
    if (monitor.budget_stopped()) {
        throw Error("plan: max_evaluations (" + std::to_string(options.budget.max_evaluations) +
                    ") is smaller than the first batch of " + options.algorithm + " (" +
                    std::to_string(monitor.pending_batch_size()) + " candidates)");
    }
    const ProgressCallback on_iteration = [&](const RunProgress& report) {
        monitor.after_batch();
        monitor.before_next_batch();
        if (progress) {
            progress(report);
        }
    };
    const RunResult run = runner.run(
        *optimizer, options.budget, [&] { return monitor.make_evaluator(model); }, on_iteration,
        monitor.budget_stop());

    PlanResult result;
    result.algorithm = options.algorithm;
    result.seed = options.seed;
    result.parameters = optimizer->parameters();
    result.budget = options.budget;
    result.threads = runner.thread_count();
    result.stop_reason = run.reason;
    if (run.reason == StopReason::cancelled && monitor.budget_stopped()) {
        result.stop_reason = StopReason::max_evaluations;
    }
    result.iterations = optimizer->iteration();
    result.evaluations = optimizer->evaluations();
    result.evaluations_to_first_feasible = monitor.first_feasible();
    result.wall_seconds = run.wall_seconds;
    result.evaluation_seconds = run.evaluation_seconds;
    result.history = optimizer->history();
    result.x = optimizer->best().x;
    result.best_cost = optimizer->best().cost;
    if (!result.x.empty()) {
        CostWorkspace workspace(model);
        result.cost = evaluate(model, result.x.data(), workspace);
    }
    return result;
}

}  // namespace trajswarm
