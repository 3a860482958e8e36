#include "cost_json.hpp"

#include <cmath>

namespace trajswarm::cli {
namespace {
// JSON has no infinity: report it as null.
nlohmann::ordered_json number(double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}
}  // namespace

nlohmann::ordered_json breakdown_to_json(const CostBreakdown& c, const CostWeights& w) {
    nlohmann::ordered_json j;
    j["total"] = number(c.total);
    j["feasible"] = c.feasible;
    j["criteria"] = {{"execution_time_s", number(c.execution_time)},
                     {"joint_distance_rad", c.joint_distance},
                     {"cartesian_length_m", c.cartesian_length},
                     {"singularity", c.singularity},
                     {"obstacle", c.obstacle}};
    j["weighted"] = {{"execution_time", number(w.execution_time * c.execution_time)},
                     {"joint_distance", w.joint_distance * c.joint_distance},
                     {"cartesian_length", w.cartesian_length * c.cartesian_length},
                     {"singularity", w.singularity * c.singularity},
                     {"obstacle", w.obstacle * c.obstacle},
                     {"penalty", c.penalty}};
    j["violations"] = {{"unreachable_samples", c.unreachable_samples},
                       {"joint_limit_samples", c.joint_limit_samples},
                       {"colliding_samples", c.colliding_samples},
                       {"uncertified_segments", c.uncertified_segments}};
    j["min_clearance_m"] = number(c.min_clearance);
    j["min_manipulability"] = number(c.min_manipulability);
    return j;
}

}  // namespace trajswarm::cli
