#include "trajswarm/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <utility>

#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/batch_evaluator.hpp"
#include "trajswarm/planning/plan_session.hpp"

namespace trajswarm {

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

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
}

}  // namespace

PlanResult plan(const CostModel& model, const PlanOptions& options,
                const ProgressCallback& progress) {
    if (options.threads < 1) {
        throw Error("plan: thread count must be at least 1");
    }
    // The session holds the run's rules (budget never exceeded, first feasible in candidate-id
    // order, stop rules after every iteration); the coordinator drives the same class over DDS.
    PlanSessionSpec spec;
    static_cast<RunRequest&>(spec) = options;
    spec.bounds = search_bounds(model.path());
    spec.has_path = true;  // a rich path may start with a coarse stage (coarse_to_fine.hpp)
    spec.path = model.path().spec();
    if (options.use_initial_guess) {
        const Eigen::VectorXd guess = model.path().initial_guess();
        spec.initial_guess.assign(guess.data(), guess.data() + guess.size());
    }
    PlanSession session(spec);

    // One CostWorkspace per thread of the pool: each result depends only on its x.
    BatchEvaluator pool(options.threads);
    std::vector<std::unique_ptr<CostWorkspace>> workspaces;
    for (std::size_t t = 0; t < pool.thread_count(); ++t) {
        workspaces.push_back(std::make_unique<CostWorkspace>(model));
    }
    const Clock::time_point started = Clock::now();
    std::vector<CostBreakdown> results;
    std::vector<std::uint64_t> ids;
    const std::vector<Candidate>* batch_in_flight = nullptr;
    auto evaluate_candidate = [&](std::size_t thread, std::size_t index) {
        results[index] = evaluate(model, (*batch_in_flight)[index].x.data(), *workspaces[thread]);
    };
    while (!session.stopped()) {
        const std::vector<Candidate>& batch = session.iteration_candidates();
        results.resize(batch.size());
        batch_in_flight = &batch;
        if (const std::exception_ptr failure = pool.run(batch.size(), evaluate_candidate)) {
            std::rethrow_exception(failure);
        }
        ids.resize(batch.size());
        for (std::size_t i = 0; i < batch.size(); ++i) {
            ids[i] = batch[i].id;
        }
        session.tell(ids, results, seconds_between(started, Clock::now()));
        if (progress) {
            RunProgress report;
            report.iteration = session.iteration();
            report.evaluations = session.evaluations();
            report.best_cost = session.optimizer().best().cost;
            report.elapsed_seconds = seconds_between(started, Clock::now());
            report.evaluations_per_second =
                report.elapsed_seconds > 0.0
                    ? static_cast<double>(session.evaluations()) / report.elapsed_seconds
                    : 0.0;
            progress(report);
        }
        if (options.stop != nullptr && options.stop->load()) {
            session.cancel();
        }
    }

    const Optimizer& optimizer = session.optimizer();
    PlanResult result;
    result.run = options;
    result.parameters = optimizer.parameters();
    result.threads = pool.thread_count();
    result.stop_reason = session.stop_reason();
    result.iterations = optimizer.iteration();
    result.evaluations = optimizer.evaluations();
    result.evaluations_to_first_feasible = session.evaluations_to_first_feasible();
    result.wall_seconds = seconds_between(started, Clock::now());
    result.evaluation_seconds = pool.busy_seconds();
    result.history = optimizer.history();
    result.x = optimizer.best().x;
    result.best_cost = optimizer.best().cost;
    if (!result.x.empty()) {
        CostWorkspace workspace(model);
        result.cost = evaluate(model, result.x.data(), workspace);
    }
    return result;
}

}  // namespace trajswarm
