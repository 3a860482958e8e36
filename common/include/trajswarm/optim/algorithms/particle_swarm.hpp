#pragma once
// Particle swarm optimisation with linearly decreasing inertia, as an ask/tell engine.
//
// Every iteration evaluates the whole swarm. Iteration 1 evaluates the initial positions (uniform
// in the bounds; particle 0 sits on the initial guess if one was set) with velocities uniform in
// [-vmax, vmax]. Afterwards, per particle i and coordinate d, with r1, r2 ~ U[0, 1) drawn per
// coordinate:
//   v = w v + c1 r1 (personal_best - x) + c2 r2 (neighbourhood_best - x),  |v| <= vmax_d,
//   x = x + v,
// vmax_d = velocity_clamp * (upper_d - lower_d). Bound handling: a coordinate leaving the box is
// clamped onto the violated bound and its velocity set to zero ("absorbing wall").
// The inertia w falls linearly from inertia_start to inertia_end over max_iterations completed
// iterations: w = inertia_start - (inertia_start - inertia_end) * min(1, t / max_iterations) with t
// the number of completed iterations; after that it stays at inertia_end. max_iterations only
// shapes this schedule; stopping is the Budget's job (set them consistently).
// Personal bests update on strict improvement; the neighbourhood best is the lowest personal best
// cost (ties: lowest particle index) over the whole swarm (topology 0, "gbest") or over particles
// i-1, i, i+1 on a ring (topology 1, "lbest", slower but more robust on multimodal costs).
//
// Parameters (name: default [range]):
//  swarm_size: 30 [1, 1e6]
//  inertia_start: 0.9 [0, 2]
//  inertia_end: 0.4 [0, 2]
//  max_iterations: 1000 [1, 1e9]    iterations over which the inertia decreases.
//  c1: 1.8 [0, 10]                  cognitive (personal best) acceleration.
//  c2: 1.8 [0, 10]                  social (neighbourhood best) acceleration.
//  velocity_clamp: 0.2 [1e-9, 2]    vmax as a fraction of each coordinate's range.
//  topology: 0 [0, 1]               0 global best, 1 ring.
//
// References: J. Kennedy, R. Eberhart, "Particle swarm optimization", ICNN 1995; Y. Shi,
// R. Eberhart, "A modified particle swarm optimizer", IEEE ICEC 1998 (inertia weight, 0.9 -> 0.4);
// J. Kennedy, R. Mendes, "Population structure and particle swarm performance", CEC 2002 (ring).
#include <cstdint>
#include <vector>

#include "trajswarm/optim/algorithms/typed_parameters.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

enum class PsoTopology { global_best = 0, ring = 1 };

// The parameters above: the initialisers are the defaults, visit() lists names, ranges and
// descriptions (typed_parameters.hpp).
struct ParticleSwarmParameters {
    std::size_t swarm_size = 30;
    double inertia_start = 0.9;
    double inertia_end = 0.4;
    std::uint64_t max_iterations = 1000;
    double c1 = 1.8;
    double c2 = 1.8;
    double velocity_clamp = 0.2;
    PsoTopology topology = PsoTopology::global_best;

    static constexpr const char* kAlgorithm = "pso";
    // The one list: member, name, range, description.
    template <typename Self, typename Visitor>
    static void visit(Self& p, Visitor&& field) {
        field(p.swarm_size, "swarm_size", 1, 1e6, "particles");
        field(p.inertia_start, "inertia_start", 0, 2, "inertia weight at the first move");
        field(p.inertia_end, "inertia_end", 0, 2, "inertia weight from max_iterations on");
        field(p.max_iterations, "max_iterations", 1, 1e9,
              "iterations over which the inertia decreases");
        field(p.c1, "c1", 0, 10, "cognitive acceleration (towards the personal best)");
        field(p.c2, "c2", 0, 10, "social acceleration (towards the neighbourhood best)");
        field(p.velocity_clamp, "velocity_clamp", 1e-9, 2, "max speed as a fraction of the range");
        field(p.topology, "topology", 0, enum_number(PsoTopology::ring), "0 global best, 1 ring");
    }
};

class ParticleSwarm : public TypedEngine<ParticleSwarmParameters> {
  public:
    ParticleSwarm(const Bounds& bounds, std::uint64_t seed, const Parameters& parameters = {});

    // Budget hook (algorithm_registry.hpp): unless overridden, max_iterations becomes the
    // iterations that fit in max_evaluations, or budget.max_iterations if that is smaller and set.
    static void fit_to_budget(AlgorithmParameters& parameters, const AlgorithmParameters& overrides,
                              const Budget& budget);

  protected:
    void propose(std::vector<std::vector<double>>& points) override;
    double absorb(const std::vector<Candidate>& batch, const std::vector<double>& costs) override;
    void snapshot_fields(SnapshotArchive& archive) override;

  private:
    std::size_t neighbourhood_best(std::size_t particle) const;
    double inertia() const;

    std::vector<double> max_velocity_;

    bool initialised_ = false;  // true once the initial positions have been proposed
    std::vector<std::vector<double>> positions_;
    std::vector<std::vector<double>> velocities_;
    std::vector<double> costs_;  // of the current positions, once evaluated
    std::vector<std::vector<double>> personal_best_positions_;
    std::vector<double> personal_best_costs_;
};

}  // namespace trajswarm
