#include "trajswarm/optim/algorithms/algorithm_registry.hpp"

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/cma_es.hpp"
#include "trajswarm/optim/algorithms/genetic_algorithm.hpp"
#include "trajswarm/optim/algorithms/particle_swarm.hpp"
#include "trajswarm/optim/algorithms/simulated_annealing.hpp"

namespace trajswarm {
namespace {

using BudgetHook = void (*)(AlgorithmParameters&, const AlgorithmParameters&, const Budget&);

struct AlgorithmEntry {
    const char* name;
    const std::vector<ParameterSpec>& (*specs)();
    const char* batch_size_parameter;
    BudgetHook fit_to_budget;  // null: nothing depends on the budget
    std::unique_ptr<Optimizer> (*make)(const Bounds&, std::uint64_t, const AlgorithmParameters&);
};

// The one place where the name=value overrides become the engine's typed parameters.
template <typename Engine>
std::unique_ptr<Optimizer> make_engine(const Bounds& bounds, std::uint64_t seed,
                                       const AlgorithmParameters& overrides) {
    validate_bounds(bounds);  // reported before the parameters, as the engines always did
    return std::make_unique<Engine>(bounds, seed, Engine::parse_parameters(overrides));
}

// In the order help texts list them.
const AlgorithmEntry kAlgorithms[] = {
    {"ga", &GeneticAlgorithm::parameter_specs, "population", nullptr,
     &make_engine<GeneticAlgorithm>},
    {"pso", &ParticleSwarm::parameter_specs, "swarm_size", &ParticleSwarm::fit_to_budget,
     &make_engine<ParticleSwarm>},
    {"sa", &SimulatedAnnealing::parameter_specs, "neighbours", &SimulatedAnnealing::fit_to_budget,
     &make_engine<SimulatedAnnealing>},
    {"cmaes", &CmaEs::parameter_specs, "lambda", &CmaEs::fit_to_budget, &make_engine<CmaEs>},
};

const AlgorithmEntry* lookup(const std::string& algorithm) {
    for (const AlgorithmEntry& entry : kAlgorithms) {
        if (algorithm == entry.name) {
            return &entry;
        }
    }
    return nullptr;
}

const AlgorithmEntry& find_algorithm(const std::string& algorithm) {
    if (const AlgorithmEntry* entry = lookup(algorithm)) {
        return *entry;
    }
    throw Error("unknown optimization algorithm '" + algorithm +
                "' (known: " + available_algorithm_list() + ")");
}

}  // namespace

std::vector<std::string> available_algorithms() {
    std::vector<std::string> names;
    for (const AlgorithmEntry& entry : kAlgorithms) {
        names.emplace_back(entry.name);
    }
    return names;
}

std::string available_algorithm_list() {
    std::string names;
    for (const AlgorithmEntry& entry : kAlgorithms) {
        names += names.empty() ? "" : ", ";
        names += entry.name;
    }
    return names;
}

bool is_algorithm(const std::string& algorithm) {
    return lookup(algorithm) != nullptr;
}

const std::vector<ParameterSpec>& parameter_specs(const std::string& algorithm) {
    return find_algorithm(algorithm).specs();
}

AlgorithmParameters default_parameters(const std::string& algorithm) {
    AlgorithmParameters defaults;
    for (const ParameterSpec& spec : parameter_specs(algorithm)) {
        defaults[spec.name] = spec.default_value;
    }
    return defaults;
}

const char* batch_size_parameter(const std::string& algorithm) {
    return find_algorithm(algorithm).batch_size_parameter;
}

void fit_parameters_to_budget(const std::string& algorithm, AlgorithmParameters& parameters,
                              const AlgorithmParameters& overrides, const Budget& budget) {
    const AlgorithmEntry& entry = find_algorithm(algorithm);
    if (entry.fit_to_budget != nullptr) {
        entry.fit_to_budget(parameters, overrides, budget);
    }
}

std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm, const Bounds& bounds,
                                          std::uint64_t seed,
                                          const AlgorithmParameters& overrides) {
    return find_algorithm(algorithm).make(bounds, seed, overrides);
}

}  // namespace trajswarm
