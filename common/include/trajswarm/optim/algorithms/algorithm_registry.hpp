#pragma once
// The engines by name: one table of {name, parameter specs, factory}, so that adding an engine is
// one row (algorithm_registry.cpp) and nothing else asks "which algorithm is this?".
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

// "ga", "pso", "sa", "cmaes".
std::vector<std::string> available_algorithms();
// The same as one comma-separated string ("ga, pso, sa, cmaes"), for help texts and errors.
std::string available_algorithm_list();
// Names, defaults, ranges and descriptions of an algorithm's parameters (Error if unknown).
const std::vector<ParameterSpec>& parameter_specs(const std::string& algorithm);
AlgorithmParameters default_parameters(const std::string& algorithm);
// Rejects an unknown algorithm or parameter name, non-finite or out-of-range values, non-integers
// for integer parameters and invalid bounds, with an Error that names them.
std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm, const Bounds& bounds,
                                          std::uint64_t seed,
                                          const AlgorithmParameters& overrides = {});

}  // namespace trajswarm
