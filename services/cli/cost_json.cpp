#include "cost_json.hpp"

#include <cmath>
#include <type_traits>

#include "trajswarm/problem/cost_breakdown_fields.hpp"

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
    // Every count of the field list is a violation (samples or segments), in the list's order.
    nlohmann::ordered_json violations = nlohmann::ordered_json::object();
    visit_cost_breakdown_fields(c, [&](const char* name, const auto& value) {
        if constexpr (std::is_same_v<std::decay_t<decltype(value)>, int>)
            violations[name] = value;
    });
    j["violations"] = violations;
    j["min_clearance_m"] = number(c.min_clearance);
    j["min_manipulability"] = number(c.min_manipulability);
    return j;
}

}  // namespace trajswarm::cli
