#include "trajswarm/optim/algorithms/algorithm_registry.hpp"

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/cma_es.hpp"
#include "trajswarm/optim/algorithms/genetic_algorithm.hpp"
#include "trajswarm/optim/algorithms/particle_swarm.hpp"
#include "trajswarm/optim/algorithms/simulated_annealing.hpp"

namespace trajswarm {
namespace {

struct AlgorithmEntry {
    const char* name;
    const std::vector<ParameterSpec>& (*specs)();
    std::unique_ptr<Optimizer> (*make)(const Bounds&, std::uint64_t, const AlgorithmParameters&);
};

template <typename Engine>
std::unique_ptr<Optimizer> make_engine(const Bounds& bounds, std::uint64_t seed,
                                       const AlgorithmParameters& overrides) {
    return std::make_unique<Engine>(bounds, seed, overrides);
}

// In the order help texts list them.
const AlgorithmEntry kAlgorithms[] = {
    {"ga", &GeneticAlgorithm::parameter_specs, &make_engine<GeneticAlgorithm>},
    {"pso", &ParticleSwarm::parameter_specs, &make_engine<ParticleSwarm>},
    {"sa", &SimulatedAnnealing::parameter_specs, &make_engine<SimulatedAnnealing>},
    {"cmaes", &CmaEs::parameter_specs, &make_engine<CmaEs>},
};

const AlgorithmEntry& find_algorithm(const std::string& algorithm) {
    for (const AlgorithmEntry& entry : kAlgorithms) {
        if (algorithm == entry.name) {
            return entry;
        }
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

std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm, const Bounds& bounds,
                                          std::uint64_t seed,
                                          const AlgorithmParameters& overrides) {
    return find_algorithm(algorithm).make(bounds, seed, overrides);
}

}  // namespace trajswarm
