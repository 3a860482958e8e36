#pragma once
// The trajectory cost as both sides of an optimiser comparison see it: a traced evaluator for our
// engines (BatchRunner) and a pagmo user-defined problem, both scoring a run by the lowest cost
// among its first `budget` evaluations, counted by the evaluator itself. Shared by
// bench_pagmo_comparison.cpp and bench_anchors.cpp.
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "trajswarm/planning/batch_runner.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Lowest cost among the first `budget` evaluations of one run, and whether that point is feasible.
struct EvaluationTrace {
    explicit EvaluationTrace(std::uint64_t budget_) : budget(budget_) {}

    void record(const CostBreakdown& cost) {
        ++count;
        if (count <= budget && cost.total < best_cost) {
            best_cost = cost.total;
            best_feasible = cost.feasible;
        }
    }

    std::uint64_t budget;
    std::uint64_t count = 0;
    double evaluation_seconds = 0;  // pagmo's side only: ours is timed by the runner
    double best_cost = std::numeric_limits<double>::infinity();
    bool best_feasible = false;
};

// Our side: the cost with its own workspace, traced.
class TracedCostEvaluator : public CandidateEvaluator {
  public:
    TracedCostEvaluator(const CostModel& model, EvaluationTrace& trace)
        : model_(model), workspace_(model), trace_(trace) {}

    double evaluate(const std::vector<double>& x) override {
        const CostBreakdown cost = trajswarm::evaluate(model_, x.data(), workspace_);
        trace_.record(cost);
        return cost.total;
    }

  private:
    const CostModel& model_;
    CostWorkspace workspace_;
    EvaluationTrace& trace_;
};

// A CostWorkspace created on first use and never copied: pagmo copies problems freely, and each
// copy must own its buffers.
class LazyWorkspace {
  public:
    LazyWorkspace() = default;
    LazyWorkspace(const LazyWorkspace&) {}
    LazyWorkspace& operator=(const LazyWorkspace&) {
        workspace_.reset();
        return *this;
    }
    LazyWorkspace(LazyWorkspace&&) = default;
    LazyWorkspace& operator=(LazyWorkspace&&) = default;

    CostWorkspace& get(const CostModel& model) const {
        if (!workspace_) {
            workspace_ = std::make_unique<CostWorkspace>(model);
        }
        return *workspace_;
    }

  private:
    mutable std::unique_ptr<CostWorkspace> workspace_;
};

// pagmo's side: the same cost as a user-defined problem. Copies share the trace (one per run).
struct TrajectoryProblem {
    TrajectoryProblem() = default;
    TrajectoryProblem(const CostModel* model_, std::shared_ptr<EvaluationTrace> trace_)
        : model(model_), trace(std::move(trace_)) {}

    pagmo::vector_double fitness(const pagmo::vector_double& x) const {
        CostWorkspace& buffers = workspace.get(*model);
        const Clock::time_point start = Clock::now();
        const CostBreakdown cost = evaluate(*model, x.data(), buffers);
        trace->evaluation_seconds += seconds_since(start);
        trace->record(cost);
        return {cost.total};
    }

    std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
        const Eigen::VectorXd& lower = model->path().lower_bounds();
        const Eigen::VectorXd& upper = model->path().upper_bounds();
        return {pagmo::vector_double(lower.data(), lower.data() + lower.size()),
                pagmo::vector_double(upper.data(), upper.data() + upper.size())};
    }

    std::string get_name() const { return "trajswarm trajectory cost"; }
    // The shared trace is not synchronised.
    pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }

    const CostModel* model = nullptr;
    std::shared_ptr<EvaluationTrace> trace;
    LazyWorkspace workspace;
};

inline std::vector<double> to_std(const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace trajswarm::bench
