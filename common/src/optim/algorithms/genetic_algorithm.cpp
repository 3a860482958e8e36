#include "trajswarm/optim/algorithms/genetic_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/typed_parameters.hpp"

namespace trajswarm {

GeneticAlgorithm::GeneticAlgorithm(const Bounds& bounds, std::uint64_t seed,
                                   const Parameters& parameters)
    : TypedEngine(bounds, seed, parameters) {
    if (params_.elites >= params_.population) {
        throw Error("parameter 'elites' of algorithm 'ga' (" + std::to_string(params_.elites) +
                    ") must be less than 'population' (" + std::to_string(params_.population) +
                    ")");
    }
    if (params_.tournament_size > params_.population) {
        throw Error("parameter 'tournament_size' of algorithm 'ga' (" +
                    std::to_string(params_.tournament_size) + ") must not exceed 'population' (" +
                    std::to_string(params_.population) + ")");
    }
}

void GeneticAlgorithm::propose(std::vector<std::vector<double>>& points) {
    const Bounds& box = bounds();
    const std::size_t dim = dimension();
    if (members_.empty()) {
        elite_indices_.clear();
        points.resize(params_.population);
        for (std::size_t i = 0; i < params_.population; ++i) {
            points[i].resize(dim);
            for (std::size_t d = 0; d < dim; ++d) {
                points[i][d] = random().uniform(box.lower[d], box.upper[d]);
            }
        }
        // Replaces member 0 after the draws, so the rest of the population is the same as without
        // a guess.
        if (has_initial_guess()) {
            points[0] = initial_guess();
        }
        return;
    }

    rank_order_.resize(params_.population);
    std::iota(rank_order_.begin(), rank_order_.end(), std::size_t{0});
    // By cost, ties by index: a stable sort's order without its temporary buffer. Costs are
    // never NaN (told NaNs become +inf); a NaN from a corrupt snapshot sorts as +inf, so the
    // order stays strict.
    const auto rank_key = [&](std::size_t i) {
        const double cost = member_costs_[i];
        return std::isnan(cost) ? std::numeric_limits<double>::infinity() : cost;
    };
    std::sort(rank_order_.begin(), rank_order_.end(), [&](std::size_t a, std::size_t b) {
        const double cost_a = rank_key(a);
        const double cost_b = rank_key(b);
        return cost_a < cost_b || (cost_a == cost_b && a < b);
    });
    elite_indices_.assign(rank_order_.begin(),
                          rank_order_.begin() + static_cast<std::ptrdiff_t>(params_.elites));
    prepare_selection();

    const std::size_t child_count = params_.population - params_.elites;
    points.resize(child_count);
    for (std::size_t made = 0; made < child_count; made += 2) {
        const std::vector<double>& first = members_[select_parent()];
        const std::vector<double>& second = members_[select_parent()];
        std::vector<double>& child_a = points[made];
        std::vector<double>& child_b = made + 1 < child_count ? points[made + 1] : spare_child_;
        if (random().uniform() < params_.crossover_probability) {
            cross(first, second, child_a, child_b);
        } else {
            child_a = first;
            child_b = second;
        }
        mutate(child_a);
        mutate(child_b);
    }
}

double GeneticAlgorithm::absorb(const std::vector<Candidate>& batch,
                                const std::vector<double>& costs) {
    // Built in the spare buffers, which then swap with the current ones: no allocation once both
    // hold a population.
    const std::size_t count = elite_indices_.size() + batch.size();
    next_members_.resize(count);
    next_costs_.resize(count);
    std::size_t next = 0;
    for (std::size_t index : elite_indices_) {
        next_members_[next].swap(members_[index]);  // members_ is replaced as a whole below
        next_costs_[next] = member_costs_[index];
        ++next;
    }
    for (std::size_t i = 0; i < batch.size(); ++i) {
        next_members_[next] = batch[i].x;
        next_costs_[next] = costs[i];
        ++next;
    }
    members_.swap(next_members_);
    member_costs_.swap(next_costs_);
    elite_indices_.clear();
    return mean_of_finite(member_costs_);
}

void GeneticAlgorithm::prepare_selection() {
    if (params_.selection == GaSelection::tournament) {
        return;
    }
    const std::size_t n = params_.population;
    std::vector<double>& weights = cumulative_weights_;
    weights.assign(n, 0.0);
    if (params_.selection == GaSelection::roulette_rank) {
        for (std::size_t rank = 0; rank < n; ++rank) {
            weights[rank_order_[rank]] = static_cast<double>(n - rank);
        }
    } else {
        double lowest = std::numeric_limits<double>::infinity();
        double highest = -std::numeric_limits<double>::infinity();
        for (double cost : member_costs_) {
            if (std::isfinite(cost)) {
                lowest = std::min(lowest, cost);
                highest = std::max(highest, cost);
            }
        }
        const double spread = highest - lowest;
        const bool any_finite = lowest <= highest;
        for (std::size_t i = 0; i < n; ++i) {
            const double cost = member_costs_[i];
            if (!any_finite) {
                weights[i] = 1.0;
            } else if (!std::isfinite(cost)) {
                weights[i] = 0.0;
            } else if (!(spread > 0.0) || !std::isfinite(spread)) {
                weights[i] = 1.0;
            } else {
                weights[i] = (highest - cost) + spread / static_cast<double>(n);
            }
        }
    }
    for (std::size_t i = 1; i < n; ++i) {
        weights[i] += weights[i - 1];
    }
}

std::size_t GeneticAlgorithm::select_parent() {
    const std::size_t n = params_.population;
    if (params_.selection == GaSelection::tournament) {
        std::size_t winner = static_cast<std::size_t>(random().below(n));
        for (std::size_t k = 1; k < params_.tournament_size; ++k) {
            const std::size_t challenger = static_cast<std::size_t>(random().below(n));
            if (member_costs_[challenger] < member_costs_[winner]) {
                winner = challenger;
            }
        }
        return winner;
    }
    const double target = random().uniform() * cumulative_weights_.back();
    const auto found =
        std::upper_bound(cumulative_weights_.begin(), cumulative_weights_.end(), target);
    return std::min(static_cast<std::size_t>(found - cumulative_weights_.begin()), n - 1);
}

void GeneticAlgorithm::cross(const std::vector<double>& first, const std::vector<double>& second,
                             std::vector<double>& child_a, std::vector<double>& child_b) {
    const Bounds& box = bounds();
    const std::size_t dim = dimension();
    child_a.resize(dim);
    child_b.resize(dim);
    switch (params_.crossover) {
        case GaCrossover::arithmetic: {
            const double weight = random().uniform();
            for (std::size_t d = 0; d < dim; ++d) {
                const double a = weight * first[d] + (1.0 - weight) * second[d];
                const double b = (1.0 - weight) * first[d] + weight * second[d];
                child_a[d] = std::min(std::max(a, box.lower[d]), box.upper[d]);
                child_b[d] = std::min(std::max(b, box.lower[d]), box.upper[d]);
            }
            break;
        }
        case GaCrossover::sbx: {
            const double exponent = 1.0 / (params_.sbx_eta + 1.0);
            for (std::size_t d = 0; d < dim; ++d) {
                child_a[d] = first[d];
                child_b[d] = second[d];
                if (random().uniform() >= 0.5 || first[d] == second[d]) {
                    continue;
                }
                const double u = random().uniform();
                const double beta = u <= 0.5 ? portable_pow(2.0 * u, exponent)
                                             : portable_pow(1.0 / (2.0 * (1.0 - u)), exponent);
                const double a = 0.5 * ((1.0 + beta) * first[d] + (1.0 - beta) * second[d]);
                const double b = 0.5 * ((1.0 - beta) * first[d] + (1.0 + beta) * second[d]);
                child_a[d] = reflect_into_bounds(a, box.lower[d], box.upper[d]);
                child_b[d] = reflect_into_bounds(b, box.lower[d], box.upper[d]);
            }
            break;
        }
        case GaCrossover::blx_alpha: {
            for (std::size_t d = 0; d < dim; ++d) {
                const double low = std::min(first[d], second[d]);
                const double high = std::max(first[d], second[d]);
                const double extension = params_.blx_alpha * (high - low);
                const double a = random().uniform(low - extension, high + extension);
                const double b = random().uniform(low - extension, high + extension);
                child_a[d] = reflect_into_bounds(a, box.lower[d], box.upper[d]);
                child_b[d] = reflect_into_bounds(b, box.lower[d], box.upper[d]);
            }
            break;
        }
    }
}

void GeneticAlgorithm::mutate(std::vector<double>& genes) {
    const Bounds& box = bounds();
    for (std::size_t d = 0; d < genes.size(); ++d) {
        if (random().uniform() >= params_.mutation_probability) {
            continue;
        }
        const double range = box.upper[d] - box.lower[d];
        const double moved = genes[d] + params_.mutation_sigma * range * random().normal();
        genes[d] = reflect_into_bounds(moved, box.lower[d], box.upper[d]);
    }
}

void GeneticAlgorithm::snapshot_fields(SnapshotArchive& archive) {
    const std::uint64_t member_count = archive.parallel_length(16, members_, member_costs_);
    if (archive.reading() && member_count != 0 && member_count != params_.population) {
        throw Error("restore: ga snapshot holds " + std::to_string(member_count) +
                    " members, expected " + std::to_string(params_.population));
    }
    for (std::size_t i = 0; i < member_count; ++i) {
        archive.field(members_[i]);
        archive.field(member_costs_[i]);
        if (archive.reading() && members_[i].size() != dimension()) {
            throw Error("restore: ga member " + std::to_string(i) + " has the wrong dimension");
        }
    }
    archive.sequence(elite_indices_, 8, [this, &archive](std::size_t& index) {
        archive.field(index);
        if (archive.reading() && index >= members_.size()) {
            throw Error("restore: ga elite index out of range");
        }
    });
}

}  // namespace trajswarm
