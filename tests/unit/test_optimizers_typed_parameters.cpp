// Typed engine parameters (typed_parameters.hpp) and the registry's budget hook: the name=value
// map becomes each engine's struct with real enums, and back into the same resolved list.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "test_functions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/algorithms/cma_es.hpp"
#include "trajswarm/optim/algorithms/genetic_algorithm.hpp"
#include "trajswarm/optim/algorithms/particle_swarm.hpp"
#include "trajswarm/optim/algorithms/simulated_annealing.hpp"
#include "trajswarm/optim/algorithms/typed_parameters.hpp"

namespace trajswarm {
namespace {

using test::box;

TEST(TypedParameters, CategoricalValuesBecomeEnums) {
    const GeneticAlgorithm::Parameters ga =
        GeneticAlgorithm::parse_parameters({{"selection", 2}, {"crossover", 0}, {"elites", 3}});
    EXPECT_EQ(ga.selection, GaSelection::roulette_cost);
    EXPECT_EQ(ga.crossover, GaCrossover::arithmetic);
    EXPECT_EQ(ga.elites, 3u);
    EXPECT_EQ(ga.population, 40u);  // default
    EXPECT_EQ(GeneticAlgorithm::parse_parameters({{"selection", 1}}).selection,
              GaSelection::roulette_rank);

    EXPECT_EQ(ParticleSwarm::parse_parameters({{"topology", 1}}).topology, PsoTopology::ring);
    EXPECT_EQ(ParticleSwarm::parse_parameters({}).topology, PsoTopology::global_best);
    EXPECT_EQ(ParticleSwarm::parse_parameters({{"max_iterations", 123}}).max_iterations, 123u);

    EXPECT_FALSE(CmaEs::parse_parameters({{"restarts", 0}}).restarts);
    EXPECT_TRUE(CmaEs::parse_parameters({}).restarts);
    EXPECT_EQ(CmaEs::parse_parameters({{"lambda", 20}}).lambda, 20u);

    const SimulatedAnnealing::Parameters sa =
        SimulatedAnnealing::parse_parameters({{"cooling", 0.5}, {"neighbours", 7}});
    EXPECT_EQ(sa.cooling, 0.5);
    EXPECT_EQ(sa.neighbours, 7u);
    EXPECT_EQ(sa.initial_step, 0.1);
}

TEST(TypedParameters, BadValuesAreRejectedWhereTheMapIsParsed) {
    EXPECT_THROW(GeneticAlgorithm::parse_parameters({{"selection", 3}}), Error);
    EXPECT_THROW(GeneticAlgorithm::parse_parameters({{"selection", 0.5}}), Error);
    EXPECT_THROW(ParticleSwarm::parse_parameters({{"topology", -1}}), Error);
    EXPECT_THROW(CmaEs::parse_parameters({{"restarts", 2}}), Error);
    EXPECT_THROW(SimulatedAnnealing::parse_parameters({{"colling", 0.5}}), Error);
    try {
        GeneticAlgorithm::parse_parameters({{"crossover", 7}});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("parameter 'crossover' of algorithm 'ga'"),
                  std::string::npos)
            << e.what();
    }
}

// The specs come from the struct: a default struct lists exactly the specs' defaults, and the
// engine reports the typed values as the same name=value list the map gave (in spec order).
TEST(TypedParameters, ResolvedListMatchesSpecsAndOverrides) {
    const std::vector<std::pair<std::string, AlgorithmParameters>> cases = {
        {"ga", {{"selection", 2}, {"population", 12}, {"mutation_sigma", 0.25}}},
        {"pso", {{"topology", 1}, {"max_iterations", 77}, {"c1", 1.5}}},
        {"sa", {{"neighbours", 5}, {"initial_temperature", 3.5}}},
        {"cmaes", {{"lambda", 10}, {"restarts", 0}, {"sigma0", 0.2}}},
    };
    for (const auto& [algorithm, overrides] : cases) {
        const std::vector<ParameterSpec>& specs = parameter_specs(algorithm);
        const auto engine = make_optimizer(algorithm, box(4, -1, 1), 3, overrides);
        const std::vector<std::pair<std::string, double>> list = engine->parameters();
        ASSERT_EQ(list.size(), specs.size()) << algorithm;
        for (std::size_t i = 0; i < specs.size(); ++i) {
            EXPECT_EQ(list[i].first, specs[i].name) << algorithm;
            const auto found = overrides.find(specs[i].name);
            const double expected =
                found == overrides.end() ? specs[i].default_value : found->second;
            EXPECT_EQ(list[i].second, expected) << algorithm << " " << specs[i].name;
        }
    }
    EXPECT_TRUE(parameter_specs("ga")[2].integer);     // selection: an enum
    EXPECT_FALSE(parameter_specs("ga")[5].integer);    // crossover_probability: a real
    EXPECT_TRUE(parameter_specs("cmaes")[2].integer);  // restarts: a flag
    EXPECT_EQ(std::string(parameter_specs("ga")[2].name), "selection");
}

// An enum parameter's range runs from 0 to its last enumerator (enum_number in the field list).
TEST(TypedParameters, EnumRangesEndAtTheLastEnumerator) {
    const auto range_of = [](const std::string& algorithm, const std::string& name) {
        for (const ParameterSpec& spec : parameter_specs(algorithm)) {
            if (name == spec.name) {
                return std::make_pair(spec.min_value, spec.max_value);
            }
        }
        ADD_FAILURE() << algorithm << " has no parameter " << name;
        return std::make_pair(0.0, 0.0);
    };
    EXPECT_EQ(range_of("ga", "selection"), std::make_pair(0.0, 2.0));
    EXPECT_EQ(range_of("ga", "crossover"), std::make_pair(0.0, 2.0));
    EXPECT_EQ(range_of("pso", "topology"), std::make_pair(0.0, 1.0));
    EXPECT_EQ(enum_number(GaCrossover::blx_alpha), 2.0);
    EXPECT_THROW(GeneticAlgorithm::parse_parameters({{"crossover", 3}}), Error);
    EXPECT_THROW(ParticleSwarm::parse_parameters({{"topology", 2}}), Error);
}

TEST(AlgorithmRegistry, BatchSizeParameterAndBudgetHook) {
    EXPECT_STREQ(batch_size_parameter("ga"), "population");
    EXPECT_STREQ(batch_size_parameter("pso"), "swarm_size");
    EXPECT_STREQ(batch_size_parameter("sa"), "neighbours");
    EXPECT_STREQ(batch_size_parameter("cmaes"), "lambda");
    EXPECT_THROW(batch_size_parameter("nelder-mead"), Error);
    EXPECT_TRUE(is_algorithm("cmaes"));
    EXPECT_FALSE(is_algorithm("CMAES"));

    Budget budget;
    budget.max_evaluations = 9000;
    AlgorithmParameters pso = default_parameters("pso");
    fit_parameters_to_budget("pso", pso, {}, budget);
    EXPECT_EQ(pso.at("max_iterations"), 300);  // 9000 / 30
    AlgorithmParameters kept = default_parameters("pso");
    fit_parameters_to_budget("pso", kept, {{"max_iterations", 5}}, budget);
    EXPECT_EQ(kept.at("max_iterations"), 1000);  // overridden: left alone
    AlgorithmParameters cma = default_parameters("cmaes");
    fit_parameters_to_budget("cmaes", cma, {}, budget);
    EXPECT_EQ(cma.at("lambda"), 38);  // floor(9000 / 235)
    AlgorithmParameters sa = default_parameters("sa");
    fit_parameters_to_budget("sa", sa, {}, budget);
    EXPECT_NEAR(std::pow(sa.at("cooling"), std::floor(8999.0 / 16)), 1e-6, 1e-12);  // n = 562
    EXPECT_NE(sa.at("cooling"), default_parameters("sa").at("cooling"));
    AlgorithmParameters ga = default_parameters("ga");
    fit_parameters_to_budget("ga", ga, {}, budget);
    EXPECT_EQ(ga, default_parameters("ga"));  // no hook
}

}  // namespace
}  // namespace trajswarm
