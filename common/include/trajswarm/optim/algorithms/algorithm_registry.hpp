#pragma once
// The engines by name: one table of {name, parameter specs, batch-size parameter, budget hook,
// factory}, so that adding an engine is one row (algorithm_registry.cpp) and nothing else asks
// "which algorithm is this?". The factory is where a name=value map (AlgorithmParameters, what
// the CLI and the wire carry) becomes the engine's typed parameter struct.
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
// True if `algorithm` names an engine of the table.
bool is_algorithm(const std::string& algorithm);
// Names, defaults, ranges and descriptions of an algorithm's parameters (Error if unknown).
const std::vector<ParameterSpec>& parameter_specs(const std::string& algorithm);
AlgorithmParameters default_parameters(const std::string& algorithm);
// The parameter that sets an algorithm's batch size ("population", "swarm_size", "neighbours",
// "lambda" (of CMA-ES's first run; IPOP restarts grow it)). Error if unknown.
const char* batch_size_parameter(const std::string& algorithm);
// The budget hook: derives, in `parameters` (the resolved values), what an engine fits to the
// evaluation budget unless `overrides` sets it: PSO's max_iterations, SA's cooling, CMA-ES's
// lambda (each engine's fit_to_budget); GA has none. Error if unknown.
void fit_parameters_to_budget(const std::string& algorithm, AlgorithmParameters& parameters,
                              const AlgorithmParameters& overrides, const Budget& budget);
// Rejects an unknown algorithm or parameter name, non-finite or out-of-range values, non-integers
// for integer parameters and invalid bounds, with an Error that names them.
std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm, const Bounds& bounds,
                                          std::uint64_t seed,
                                          const AlgorithmParameters& overrides = {});

}  // namespace trajswarm
