#pragma once
// Batch simulated annealing with geometric cooling and an adaptive Gaussian step, as an ask/tell
// engine that keeps many workers busy.
//
// Iteration 1 evaluates the start point alone (the initial guess if set, otherwise uniform in the
// bounds). Every later iteration evaluates `neighbours` points around the current point,
//   y_j = x + step * (upper - lower) * N(0, I),  each coordinate reflected into the bounds,
// and then, in candidate-id order, draws u_j ~ U[0, 1) and calls neighbour j acceptable when
//   cost_j <= cost(x)  or  cost_j - cost(x) < -T ln(u_j)      (Metropolis criterion).
// The move goes to the lowest-cost acceptable neighbour (ties: lowest id); with none, x stays.
// This is "best of the k" with a Metropolis filter: the k proposals stand for k sequential trials
// from the same point, of which the best survivor is kept.
//
// Step adaptation: the acceptable fraction of the k neighbours estimates the acceptance ratio; the
// step (a fraction of the range) is multiplied by step_adaptation when that ratio exceeds
// target_acceptance and divided by it otherwise, then kept in [1e-15, 1]. At high temperature this
// widens the search to the whole box; once the temperature is low it becomes Rechenberg's 1/5
// success rule (with the default target 0.2), which converges linearly on smooth basins.
// Cooling: T <- cooling * T after every neighbour iteration. initial_temperature 0 (the default)
// chooses T0 from the first neighbour batch so that its mean uphill cost difference would be
// accepted with probability 1/2: T0 = mean(uphill delta) / ln 2 (if no neighbour is finite and
// uphill, the mean |delta| of the finite ones; if none, 1).
//
// Parameters (name: default [range]):
//  neighbours: 16 [1, 1e6]               candidates per iteration.
//  initial_temperature: 0 [0, 1e300]     0 = automatic (above).
//  cooling: 0.99 [0, 1]                  geometric factor per iteration (the planner derives it
//                                        from the budget: fit_to_budget below).
//  initial_step: 0.1 [1e-12, 1]          fraction of the range.
//  target_acceptance: 0.2 [0.001, 0.999]
//  step_adaptation: 1.2 [1, 10]          1 disables the adaptation.
//
// References: S. Kirkpatrick, C. D. Gelatt, M. P. Vecchi, "Optimization by simulated annealing",
// Science 220, 1983; N. Metropolis et al., "Equation of state calculations by fast computing
// machines", J. Chem. Phys. 21, 1953; A. Corana et al., "Minimizing multimodal functions of
// continuous variables with the simulated annealing algorithm", ACM TOMS 13, 1987 (step control by
// acceptance ratio); I. Rechenberg, "Evolutionsstrategie", 1973 (1/5 success rule).
#include <cstdint>
#include <vector>

#include "trajswarm/optim/algorithms/typed_parameters.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

// The parameters above: the initialisers are the defaults, visit() lists names, ranges and
// descriptions (typed_parameters.hpp).
struct SimulatedAnnealingParameters {
    std::size_t neighbours = 16;
    double initial_temperature = 0;
    double cooling = 0.99;
    double initial_step = 0.1;
    double target_acceptance = 0.2;
    double step_adaptation = 1.2;

    static constexpr const char* kAlgorithm = "sa";
    // The one list: member, name, range, description.
    template <typename Self, typename Visitor>
    static void visit(Self& p, Visitor&& field) {
        field(p.neighbours, "neighbours", 1, 1e6, "candidates per iteration");
        field(p.initial_temperature, "initial_temperature", 0, 1e300,
              "T0; 0 = chosen from the first batch");
        field(p.cooling, "cooling", 0, 1, "geometric cooling factor per iteration");
        field(p.initial_step, "initial_step", 1e-12, 1,
              "neighbourhood std-dev, fraction of the range");
        field(p.target_acceptance, "target_acceptance", 0.001, 0.999,
              "acceptance ratio the step aims at");
        field(p.step_adaptation, "step_adaptation", 1, 10,
              "step factor per iteration (1 = fixed step)");
    }
};

class SimulatedAnnealing : public TypedEngine<SimulatedAnnealingParameters> {
  public:
    SimulatedAnnealing(const Bounds& bounds, std::uint64_t seed, const Parameters& parameters = {});

    // Budget hook (algorithm_registry.hpp): unless overridden, cooling such that T reaches 1e-6
    // T0 as the budget (max_evaluations and/or max_iterations) runs out.
    static void fit_to_budget(AlgorithmParameters& parameters, const AlgorithmParameters& overrides,
                              const Budget& budget);

    double temperature() const { return temperature_; }
    double step() const { return step_; }  // fraction of the range

  protected:
    void propose(std::vector<std::vector<double>>& points) override;
    double absorb(const std::vector<Candidate>& batch, const std::vector<double>& costs) override;
    void snapshot_fields(SnapshotArchive& archive) override;

  private:
    void choose_initial_temperature(const std::vector<double>& costs);

    bool started_ = false;             // the start point has been evaluated
    bool temperature_chosen_ = false;  // T0 is known (given, or chosen automatically)
    double temperature_;
    double step_;
    std::vector<double> current_;
    double current_cost_;
};

}  // namespace trajswarm
