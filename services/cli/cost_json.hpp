#pragma once
// JSON views of cost results shared by `evaluate` and `plan`.
#include <nlohmann/json.hpp>

#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::cli {

nlohmann::ordered_json breakdown_to_json(const CostBreakdown& c, const CostWeights& weights);

}  // namespace trajswarm::cli
