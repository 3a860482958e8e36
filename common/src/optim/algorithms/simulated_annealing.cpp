#include "trajswarm/optim/algorithms/simulated_annealing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajswarm/core/error.hpp"
#include "trajswarm/core/random.hpp"
#include "trajswarm/optim/algorithms/typed_parameters.hpp"

namespace trajswarm {
namespace {

constexpr double kLn2 = 0.69314718055994530942;
constexpr double kMinStep = 1e-15;
constexpr double kMaxStep = 1.0;

}  // namespace

void SimulatedAnnealing::fit_to_budget(AlgorithmParameters& parameters,
                                       const AlgorithmParameters& overrides, const Budget& budget) {
    if (overrides.count("cooling") != 0) {
        return;
    }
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

SimulatedAnnealing::SimulatedAnnealing(const Bounds& bounds, std::uint64_t seed,
                                       const Parameters& parameters)
    : TypedEngine(bounds, seed, parameters),
      temperature_(params_.initial_temperature),
      step_(params_.initial_step),
      current_cost_(std::numeric_limits<double>::infinity()) {
    temperature_chosen_ = temperature_ > 0.0;
}

void SimulatedAnnealing::propose(std::vector<std::vector<double>>& points) {
    const Bounds& box = bounds();
    const std::size_t dim = dimension();
    if (!started_) {
        points.resize(1);
        if (has_initial_guess()) {
            points[0] = initial_guess();
        } else {
            points[0].resize(dim);
            for (std::size_t d = 0; d < dim; ++d) {
                points[0][d] = random().uniform(box.lower[d], box.upper[d]);
            }
        }
        return;
    }
    points.resize(params_.neighbours);
    for (std::vector<double>& point : points) {
        point.resize(dim);
        random().normals(point.data(), dim);  // the steps' N(0, 1) draws, turned into the point
        for (std::size_t d = 0; d < dim; ++d) {
            const double range = box.upper[d] - box.lower[d];
            const double moved = current_[d] + step_ * range * point[d];
            point[d] = reflect_into_bounds(moved, box.lower[d], box.upper[d]);
        }
    }
}

void SimulatedAnnealing::choose_initial_temperature(const std::vector<double>& costs) {
    double uphill_sum = 0.0;
    std::size_t uphill_count = 0;
    double absolute_sum = 0.0;
    std::size_t finite_count = 0;
    for (double cost : costs) {
        const double delta = cost - current_cost_;
        if (!std::isfinite(delta)) {
            continue;
        }
        absolute_sum += std::fabs(delta);
        ++finite_count;
        if (delta > 0.0) {
            uphill_sum += delta;
            ++uphill_count;
        }
    }
    double mean_delta = 0.0;
    if (uphill_count > 0) {
        mean_delta = uphill_sum / static_cast<double>(uphill_count);
    } else if (finite_count > 0) {
        mean_delta = absolute_sum / static_cast<double>(finite_count);
    }
    temperature_ = mean_delta > 0.0 ? mean_delta / kLn2 : 1.0;
    temperature_chosen_ = true;
}

double SimulatedAnnealing::absorb(const std::vector<Candidate>& batch,
                                  const std::vector<double>& costs) {
    if (!started_) {
        current_ = batch.front().x;
        current_cost_ = costs.front();
        started_ = true;
        return mean_of_finite(costs);
    }
    if (!temperature_chosen_) {
        choose_initial_temperature(costs);
    }
    std::size_t chosen = batch.size();
    std::size_t acceptable = 0;
    for (std::size_t j = 0; j < batch.size(); ++j) {
        const double u = random().uniform();
        const double delta = costs[j] - current_cost_;
        const bool accepted = costs[j] <= current_cost_ ||
                              (temperature_ > 0.0 && delta < -temperature_ * portable_log(u));
        if (!accepted) {
            continue;
        }
        ++acceptable;
        if (chosen == batch.size() || costs[j] < costs[chosen]) {
            chosen = j;
        }
    }
    if (chosen < batch.size()) {
        current_ = batch[chosen].x;
        current_cost_ = costs[chosen];
    }
    const double ratio = static_cast<double>(acceptable) / static_cast<double>(batch.size());
    step_ = ratio > params_.target_acceptance ? step_ * params_.step_adaptation
                                              : step_ / params_.step_adaptation;
    step_ = std::min(std::max(step_, kMinStep), kMaxStep);
    temperature_ *= params_.cooling;
    return mean_of_finite(costs);
}

void SimulatedAnnealing::snapshot_fields(SnapshotArchive& archive) {
    archive.field(started_);
    archive.field(temperature_chosen_);
    archive.field(temperature_);
    archive.field(step_);
    archive.field(current_);
    archive.field(current_cost_);
    if (archive.reading() && started_ && current_.size() != dimension()) {
        throw Error("restore: sa current point has the wrong dimension");
    }
}

}  // namespace trajswarm
