#include "best_claims.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include <spdlog/spdlog.h>

namespace trajswarm::coordinator {

std::size_t verify_best_claims(const CostModel& model, const PlanSession& session,
                               const std::vector<std::uint64_t>& ids,
                               std::vector<CostBreakdown>& results, const std::string& request_id) {
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    const BestPoint& best = session.optimizer().best();
    const double to_beat = best.x.empty() ? kInfinity : best.cost;
    std::map<std::uint64_t, const std::vector<double>*> x_of;
    for (const Candidate& c : session.iteration_candidates()) {
        x_of[c.id] = &c.x;
    }
    std::vector<std::size_t> order(ids.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = i;
    }
    // NaN claims rank as +inf, as the optimiser ranks them.
    const auto rank = [&](std::size_t i) {
        return std::isnan(results[i].total) ? kInfinity : results[i].total;
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return rank(a) < rank(b); });
    // A claim below `floor` would become the best; a corrected candidate's real cost is a
    // candidate for the best itself.
    double floor = to_beat;
    std::size_t corrected = 0;
    std::optional<CostWorkspace> workspace;
    for (const std::size_t i : order) {
        if (!(rank(i) < floor)) {
            break;  // no claim left that would become the best
        }
        const auto x = x_of.find(ids[i]);
        if (x == x_of.end()) {
            break;
        }
        if (!workspace) {
            workspace.emplace(model);
        }
        const CostBreakdown actual = evaluate(model, x->second->data(), *workspace);
        if (results[i].total == actual.total ||
            (std::isnan(results[i].total) && std::isnan(actual.total))) {
            break;  // the claim holds: it may become the best
        }
        spdlog::warn(
            "request '{}': candidate {} was answered with cost {:.17g}, its cost is {:.17g}; "
            "using the coordinator's",
            request_id, ids[i], results[i].total, actual.total);
        results[i] = actual;
        ++corrected;
        if (!std::isnan(actual.total)) {
            floor = std::min(floor, actual.total);
        }
    }
    return corrected;
}

}  // namespace trajswarm::coordinator
