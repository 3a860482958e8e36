#pragma once
// Coarse-to-fine planning (issue 16, item 5): on a path with many free control points, the
// engine first searches a nested coarse layout (path_refinement.hpp), each coarse candidate
// refined exactly into the fine decision vector before it is evaluated; after a share of the
// budget a fresh engine of the same algorithm continues in the fine decision vector, seeded with
// the best point so far (GA member 0, PSO particle 0, SA's start); CMA-ES's fine engine instead
// continues the coarse run's distribution mapped through the refinement (its mean refined, its
// step, covariance J C J^T plus a small isotropic term, J the refinement's Jacobian). The search
// in few dimensions finds the basin; the fine stage then has the richer path's freedom.
//
// It is an Optimizer like the engines: it proposes fine candidates only, so whoever evaluates
// them (the planner's threads, the coordinator's workers) needs nothing new; its best point,
// history and counts are the fine run's; serialize() holds the current stage's engine, restore
// (through make_plan_optimizer's factory) continues it bit-identically. Seeded: the coarse
// engine gets the run's seed, the fine engine one derived from it.
//
// Planner parameters (on top of every engine's, through --param):
//   coarse_control_points  (default 8; 0 = off): run a coarse stage when the path has more free
//       control points than this and a nested layout of at most this many exists (the largest);
//   coarse_fraction (default 0.5): the share of max_evaluations the coarse stage may spend;
//   fine_warm_start (default 1): CMA-ES's fine stage continues the coarse distribution (1) or
//       starts afresh at the best point with sigma0 = fine_sigma0 (0, the former behaviour);
//   fine_isotropic_share (default 0.1): warm start, the variance added to every direction, a
//       share of the mapped covariance's mean variance;
//   fine_sigma0 (default 0.05): CMA-ES's sigma0 in a fresh fine stage (its sigma0 of 0.3 of the
//       range would sample far from the coarse best, and the fine stage then never improved on
//       it: two_obstacles, 16 and 32 points).
// Without max_evaluations in the budget, or without a path, there is no coarse stage.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/path/path_model.hpp"

namespace trajswarm {

// The planner's own parameters (coarse_control_points, coarse_fraction, fine_sigma0,
// fine_warm_start, fine_isotropic_share): names, defaults, ranges.
const std::vector<ParameterSpec>& coarse_to_fine_parameter_specs();

// Free control points of the coarse stage a run with these overrides and budget would use on
// `path`; 0 when it runs the engine alone. Throws Error for a bad planner parameter value.
int coarse_stage_control_points(const PathSpec* path, const AlgorithmParameters& overrides,
                                const Budget& budget);

// The engine a plan runs: the coarse-to-fine composition when coarse_stage_control_points > 0,
// else make_optimizer(algorithm, bounds, seed, resolve_parameters(algorithm, overrides, budget))
// with the planner parameters taken out of `overrides`. `path` may be null (no coarse stage).
std::unique_ptr<Optimizer> make_plan_optimizer(const std::string& algorithm, const Bounds& bounds,
                                               std::uint64_t seed,
                                               const AlgorithmParameters& overrides,
                                               const Budget& budget, const PathSpec* path);

// What Optimizer::restore needs to rebuild what make_plan_optimizer made with these arguments.
Optimizer::Factory plan_optimizer_factory(const PathSpec* path,
                                          const AlgorithmParameters& overrides,
                                          const Budget& budget);

}  // namespace trajswarm
