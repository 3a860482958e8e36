#pragma once
// Real-coded generational genetic algorithm with elitism, as an ask/tell engine.
//
// Iteration 1 evaluates the initial population (uniform in the bounds; member 0 is the initial
// guess if one was set). Every later iteration breeds population - elites children from the
// current population and evaluates only them; the `elites` best members (ties: lower index) are
// carried over unchanged with their known cost. Children replace everybody else.
//
// Breeding a pair: two parents by selection, crossover with probability crossover_probability
// (otherwise copies), then Gaussian mutation of each gene with probability mutation_probability:
// x += mutation_sigma * (upper - lower) * N(0, 1). Bound handling: every gene produced by SBX,
// BLX-alpha or mutation is reflected back into the bounds (reflect_into_bounds); arithmetic
// crossover of feasible parents is feasible by convexity.
//
// Parameters (name: default [range]):
//  population: 40 [2, 1e6]          members per generation.
//  elites: 2 [0, 1e6]               carried unchanged, not re-evaluated; must be < population.
//  selection: 0 [0, 2]              0 tournament, 1 roulette on linear rank (best weight N, worst
//                                   1), 2 roulette on shifted cost (weight = worst finite cost -
//                                   cost + spread / population, so the worst keeps a small
//                                   chance; non-finite costs get weight 0; if no two finite costs
//                                   differ, the finite ones are equally likely, and if none is
//                                   finite all are). Both roulettes are robust to +inf.
//  tournament_size: 2 [1, 1e6]      k members drawn with replacement, the best wins; <= population.
//  crossover: 1 [0, 2]              0 whole arithmetic (one weight a ~ U[0,1) per pair),
//                                   1 SBX (Deb & Agrawal 1995, per gene with probability 1/2),
//                                   2 BLX-alpha (Eshelman & Schaffer 1993).
//  crossover_probability: 0.9 [0, 1]
//  sbx_eta: 15 [0, 1000]            SBX distribution index; larger = children nearer the parents.
//  blx_alpha: 0.5 [0, 10]           BLX interval extension on each side, in parent distances.
//  mutation_probability: 0.1 [0, 1] per gene; about 1 / dimension is the usual choice.
//  mutation_sigma: 0.1 [0, 10]      standard deviation as a fraction of each coordinate's range.
//
// References: D. E. Goldberg, "Genetic Algorithms in Search, Optimization and Machine Learning",
// 1989; K. Deb, R. B. Agrawal, "Simulated binary crossover for continuous search space", Complex
// Systems 9, 1995; L. J. Eshelman, J. D. Schaffer, "Real-coded genetic algorithms and
// interval-schemata", FOGA 2, 1993.
#include <cstdint>
#include <vector>

#include "trajswarm/optim/algorithms/typed_parameters.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

enum class GaSelection { tournament = 0, roulette_rank = 1, roulette_cost = 2 };
enum class GaCrossover { arithmetic = 0, sbx = 1, blx_alpha = 2 };

// The parameters above: the initialisers are the defaults, visit() lists names, ranges and
// descriptions (typed_parameters.hpp).
struct GeneticAlgorithmParameters {
    std::size_t population = 40;
    std::size_t elites = 2;
    GaSelection selection = GaSelection::tournament;
    std::size_t tournament_size = 2;
    GaCrossover crossover = GaCrossover::sbx;
    double crossover_probability = 0.9;
    double sbx_eta = 15;
    double blx_alpha = 0.5;
    double mutation_probability = 0.1;
    double mutation_sigma = 0.1;

    static constexpr const char* kAlgorithm = "ga";
    // The one list: member, name, range, description.
    template <typename Self, typename Visitor>
    static void visit(Self& p, Visitor&& field) {
        field(p.population, "population", 2, 1e6, "members per generation");
        field(p.elites, "elites", 0, 1e6, "best members carried unchanged (< population)");
        field(p.selection, "selection", 0, enum_number(GaSelection::roulette_cost),
              "0 tournament, 1 roulette on rank, 2 roulette on cost");
        field(p.tournament_size, "tournament_size", 1, 1e6,
              "members per tournament (<= population)");
        field(p.crossover, "crossover", 0, enum_number(GaCrossover::blx_alpha),
              "0 arithmetic, 1 SBX, 2 BLX-alpha");
        field(p.crossover_probability, "crossover_probability", 0, 1,
              "probability that a pair is crossed");
        field(p.sbx_eta, "sbx_eta", 0, 1000, "SBX distribution index");
        field(p.blx_alpha, "blx_alpha", 0, 10, "BLX-alpha interval extension");
        field(p.mutation_probability, "mutation_probability", 0, 1,
              "per-gene mutation probability");
        field(p.mutation_sigma, "mutation_sigma", 0, 10,
              "mutation std-dev as a fraction of the range");
    }
};

class GeneticAlgorithm : public TypedEngine<GeneticAlgorithmParameters> {
  public:
    // Throws Error if elites >= population or tournament_size > population.
    GeneticAlgorithm(const Bounds& bounds, std::uint64_t seed, const Parameters& parameters = {});

  protected:
    void propose(std::vector<std::vector<double>>& points) override;
    double absorb(const std::vector<Candidate>& batch, const std::vector<double>& costs) override;
    void snapshot_fields(SnapshotArchive& archive) override;

  private:
    std::size_t select_parent();
    void cross(const std::vector<double>& first, const std::vector<double>& second,
               std::vector<double>& child_a, std::vector<double>& child_b);
    void mutate(std::vector<double>& genes);
    void prepare_selection();

    // Current population (empty before the first generation is evaluated), and its costs.
    std::vector<std::vector<double>> members_;
    std::vector<double> member_costs_;
    // Indices of the elites carried into the generation being evaluated.
    std::vector<std::size_t> elite_indices_;

    // Scratch, rebuilt in every propose().
    std::vector<std::size_t> rank_order_;
    std::vector<double> cumulative_weights_;
    // Second child of the last pair when the child count is odd (discarded).
    std::vector<double> spare_child_;
    // Scratch of absorb(): the next population is built here, then swapped in.
    std::vector<std::vector<double>> next_members_;
    std::vector<double> next_costs_;
};

}  // namespace trajswarm
