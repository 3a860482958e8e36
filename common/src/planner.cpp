#include "trajswarm/planner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>

#include "trajswarm/error.hpp"
#include "trajswarm/plan_session.hpp"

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
        // Tournaments of 5 instead of the engine's 2. With 2, the population can settle in a
        // basin where the path crosses an obstacle (two_obstacles, 20,000 evaluations: seed 4 of
        // 1..20 ends infeasible). 3 fixed that (seeds 1..50 feasible), but its median stayed
        // above pagmo's sga on free at 9,901 evaluations (+3.6%); 5 is below it on all three
        // scenarios, and seeds 1..10 end feasible at 20,000 on every scenario (two_obstacles:
        // 48 of seeds 1..50). Measurements in docs/algorithms.md.
        parameters["tournament_size"] = 5;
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

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
}

// Evaluates one iteration's candidates on a fixed pool of threads (the calling thread is one of
// them): an atomic index hands the candidates out, every thread owns a CostWorkspace, so each
// result depends only on its x and the pool allocates nothing per candidate.
class EvaluationPool {
  public:
    EvaluationPool(const CostModel& model, std::size_t threads) : model_(model), clocks_(threads) {
        workspaces_.reserve(threads);
        for (std::size_t t = 0; t < threads; ++t) {
            workspaces_.push_back(std::make_unique<CostWorkspace>(model));
        }
        workers_.reserve(threads - 1);
        for (std::size_t t = 1; t < threads; ++t) {
            workers_.emplace_back([this, t] { worker_loop(t); });
        }
    }

    ~EvaluationPool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            shutting_down_ = true;
        }
        start_.notify_all();
        for (std::thread& worker : workers_) {
            worker.join();
        }
    }

    EvaluationPool(const EvaluationPool&) = delete;
    EvaluationPool& operator=(const EvaluationPool&) = delete;

    std::size_t thread_count() const { return workspaces_.size(); }

    // results[i] = evaluate(model, candidates[i].x); rethrows the first exception of a thread.
    void evaluate(const std::vector<Candidate>& candidates, std::vector<CostBreakdown>& results) {
        results.resize(candidates.size());
        {
            std::lock_guard<std::mutex> lock(mutex_);
            candidates_ = &candidates;
            results_ = results.data();
            failure_ = nullptr;
            next_.store(0, std::memory_order_relaxed);
            busy_ = workers_.size();
            ++generation_;
        }
        start_.notify_all();
        work(0);
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return busy_ == 0; });
        if (failure_) {
            std::rethrow_exception(failure_);
        }
    }

    double evaluation_seconds() const {
        double total = 0.0;
        for (const ThreadClock& clock : clocks_) {
            total += clock.seconds;
        }
        return total;
    }

  private:
    void worker_loop(std::size_t thread) {
        std::uint64_t seen = 0;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mutex_);
                start_.wait(lock, [&] { return shutting_down_ || generation_ != seen; });
                if (shutting_down_) {
                    return;
                }
                seen = generation_;
            }
            work(thread);
            std::lock_guard<std::mutex> lock(mutex_);
            if (--busy_ == 0) {
                done_.notify_one();
            }
        }
    }

    void work(std::size_t thread) {
        CostWorkspace& workspace = *workspaces_[thread];
        const std::vector<Candidate>& candidates = *candidates_;
        double& seconds = clocks_[thread].seconds;
        for (;;) {
            const std::size_t index = next_.fetch_add(1, std::memory_order_relaxed);
            if (index >= candidates.size()) {
                return;
            }
            const Clock::time_point started = Clock::now();
            try {
                results_[index] =
                    trajswarm::evaluate(model_, candidates[index].x.data(), workspace);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!failure_) {
                    failure_ = std::current_exception();
                }
                next_.store(candidates.size(), std::memory_order_relaxed);
            }
            seconds += seconds_between(started, Clock::now());
        }
    }

    struct alignas(64) ThreadClock {  // one cache line per thread
        double seconds = 0.0;
    };

    const CostModel& model_;
    std::vector<std::unique_ptr<CostWorkspace>> workspaces_;
    std::vector<ThreadClock> clocks_;
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable start_;
    std::condition_variable done_;
    std::uint64_t generation_ = 0;
    std::size_t busy_ = 0;
    bool shutting_down_ = false;
    const std::vector<Candidate>* candidates_ = nullptr;  // written under the mutex
    CostBreakdown* results_ = nullptr;
    std::exception_ptr failure_;
    std::atomic<std::size_t> next_{0};
};

}  // namespace

PlanResult plan(const CostModel& model, const PlanOptions& options,
                const ProgressCallback& progress) {
    if (options.threads < 1) {
        throw Error("plan: thread count must be at least 1");
    }
    // The session holds the run's rules (budget never exceeded, first feasible in candidate-id
    // order, stop rules after every iteration); the coordinator drives the same class over DDS.
    PlanSessionSpec spec;
    spec.algorithm = options.algorithm;
    spec.seed = options.seed;
    spec.parameters = options.parameters;
    spec.budget = options.budget;
    spec.bounds = search_bounds(model.path());
    if (options.use_initial_guess) {
        const Eigen::VectorXd guess = model.path().initial_guess();
        spec.initial_guess.assign(guess.data(), guess.data() + guess.size());
    }
    PlanSession session(spec);

    EvaluationPool pool(model, options.threads);
    const Clock::time_point started = Clock::now();
    std::vector<CostBreakdown> results;
    std::vector<std::uint64_t> ids;
    while (!session.stopped()) {
        const std::vector<Candidate>& batch = session.iteration_candidates();
        pool.evaluate(batch, results);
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
    result.algorithm = options.algorithm;
    result.seed = options.seed;
    result.parameters = optimizer.parameters();
    result.budget = options.budget;
    result.threads = pool.thread_count();
    result.stop_reason = session.stop_reason();
    result.iterations = optimizer.iteration();
    result.evaluations = optimizer.evaluations();
    result.evaluations_to_first_feasible = session.evaluations_to_first_feasible();
    result.wall_seconds = seconds_between(started, Clock::now());
    result.evaluation_seconds = pool.evaluation_seconds();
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
