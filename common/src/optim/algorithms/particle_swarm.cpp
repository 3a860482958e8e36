#include "trajswarm/optim/algorithms/particle_swarm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/typed_parameters.hpp"

namespace trajswarm {
namespace {

// One value per particle: a count, then the rows. Reading checks the swarm size and dimension.
void particle_rows(SnapshotArchive& archive, std::vector<std::vector<double>>& rows,
                   std::size_t expected_rows, std::size_t expected_columns) {
    std::uint64_t count = rows.size();
    archive.length(count, 8);
    if (archive.reading()) {
        if (count != expected_rows) {
            throw Error("restore: pso snapshot holds " + std::to_string(count) +
                        " particles, expected " + std::to_string(expected_rows));
        }
        rows.resize(count);
    }
    for (std::vector<double>& row : rows) {
        archive.field(row);
        if (archive.reading() && row.size() != expected_columns) {
            throw Error("restore: pso particle of the wrong dimension");
        }
    }
}

}  // namespace

void ParticleSwarm::fit_to_budget(AlgorithmParameters& parameters,
                                  const AlgorithmParameters& overrides, const Budget& budget) {
    if (overrides.count("max_iterations") != 0) {
        return;
    }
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

ParticleSwarm::ParticleSwarm(const Bounds& bounds, std::uint64_t seed, const Parameters& parameters)
    : TypedEngine(bounds, seed, parameters) {
    const double clamp = params_.velocity_clamp;
    max_velocity_.resize(dimension());
    for (std::size_t d = 0; d < dimension(); ++d) {
        max_velocity_[d] = clamp * (this->bounds().upper[d] - this->bounds().lower[d]);
    }
}

double ParticleSwarm::inertia() const {
    const double progress = std::min(
        1.0, static_cast<double>(iteration()) / static_cast<double>(params_.max_iterations));
    return params_.inertia_start - (params_.inertia_start - params_.inertia_end) * progress;
}

std::size_t ParticleSwarm::neighbourhood_best(std::size_t particle) const {
    if (params_.topology == PsoTopology::global_best) {
        return static_cast<std::size_t>(
            std::min_element(personal_best_costs_.begin(), personal_best_costs_.end()) -
            personal_best_costs_.begin());
    }
    const std::size_t n = params_.swarm_size;
    const std::size_t left = (particle + n - 1) % n;
    const std::size_t right = (particle + 1) % n;
    std::size_t best = std::min({left, particle, right});
    for (std::size_t candidate : {left, particle, right}) {
        const double cost = personal_best_costs_[candidate];
        if (cost < personal_best_costs_[best] ||
            (cost == personal_best_costs_[best] && candidate < best)) {
            best = candidate;
        }
    }
    return best;
}

void ParticleSwarm::propose(std::vector<std::vector<double>>& points) {
    const Bounds& box = bounds();
    const std::size_t dim = dimension();
    if (!initialised_) {
        positions_.assign(params_.swarm_size, std::vector<double>(dim));
        velocities_.assign(params_.swarm_size, std::vector<double>(dim));
        for (std::size_t i = 0; i < params_.swarm_size; ++i) {
            for (std::size_t d = 0; d < dim; ++d) {
                positions_[i][d] = random().uniform(box.lower[d], box.upper[d]);
                velocities_[i][d] = random().uniform(-max_velocity_[d], max_velocity_[d]);
            }
        }
        if (has_initial_guess()) {
            positions_[0] = initial_guess();
        }
        personal_best_positions_ = positions_;
        personal_best_costs_.assign(params_.swarm_size, std::numeric_limits<double>::infinity());
        costs_.assign(params_.swarm_size, std::numeric_limits<double>::infinity());
        initialised_ = true;
        points = positions_;
        return;
    }

    const double w = inertia();
    // Personal bests do not change during the move, so the global best is one look-up.
    const std::size_t global_best = neighbourhood_best(0);
    for (std::size_t i = 0; i < params_.swarm_size; ++i) {
        const std::size_t guide =
            params_.topology == PsoTopology::global_best ? global_best : neighbourhood_best(i);
        const std::vector<double>& own_best = personal_best_positions_[i];
        const std::vector<double>& guide_best = personal_best_positions_[guide];
        std::vector<double>& x = positions_[i];
        std::vector<double>& v = velocities_[i];
        for (std::size_t d = 0; d < dim; ++d) {
            const double r1 = random().uniform();
            const double r2 = random().uniform();
            double speed = w * v[d] + params_.c1 * r1 * (own_best[d] - x[d]) +
                           params_.c2 * r2 * (guide_best[d] - x[d]);
            speed = std::min(std::max(speed, -max_velocity_[d]), max_velocity_[d]);
            double moved = x[d] + speed;
            if (moved < box.lower[d]) {
                moved = box.lower[d];
                speed = 0.0;
            } else if (moved > box.upper[d]) {
                moved = box.upper[d];
                speed = 0.0;
            }
            x[d] = moved;
            v[d] = speed;
        }
    }
    points = positions_;
}

double ParticleSwarm::absorb(const std::vector<Candidate>& batch,
                             const std::vector<double>& costs) {
    for (std::size_t i = 0; i < batch.size(); ++i) {
        costs_[i] = costs[i];
        if (costs[i] < personal_best_costs_[i]) {
            personal_best_costs_[i] = costs[i];
            personal_best_positions_[i] = batch[i].x;
        }
    }
    return mean_of_finite(costs_);
}

void ParticleSwarm::snapshot_fields(SnapshotArchive& archive) {
    archive.field(initialised_);
    if (!initialised_) {
        return;
    }
    const std::size_t dim = dimension();
    particle_rows(archive, positions_, params_.swarm_size, dim);
    particle_rows(archive, velocities_, params_.swarm_size, dim);
    archive.field(costs_);
    particle_rows(archive, personal_best_positions_, params_.swarm_size, dim);
    archive.field(personal_best_costs_);
    if (archive.reading() && (costs_.size() != params_.swarm_size ||
                              personal_best_costs_.size() != params_.swarm_size)) {
        throw Error("restore: pso snapshot costs do not match the swarm size");
    }
}

}  // namespace trajswarm
