#include "best_claims.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <spdlog/spdlog.h>

namespace trajswarm::coordinator {

std::size_t verify_best_claims(const CostModel& model, const PlanSession& session,
                               const std::vector<std::uint64_t>& ids,
                               std::vector<CostBreakdown>& results, const std::string& request_id,
                               std::unique_ptr<CostWorkspace>& workspace) {
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    const BestPoint& best = session.optimizer().best();
    const double to_beat = best.x.empty() ? kInfinity : best.cost;
    // NaN claims rank as +inf, as the optimiser ranks them.
    const auto rank = [&](std::size_t i) {
        return std::isnan(results[i].total) ? kInfinity : results[i].total;
    };
    // Only claims below the best so far can become the best (usually none or a few of the
    // iteration): those, cheapest first. No per-candidate work beyond this scan.
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < ids.size(); ++i) {
        if (rank(i) < to_beat) {
            order.push_back(i);
        }
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return rank(a) < rank(b); });
    // The iteration's candidates come in id order from the optimiser's ask().
    const std::vector<Candidate>& candidates = session.iteration_candidates();
    const bool by_id =
        std::is_sorted(candidates.begin(), candidates.end(),
                       [](const Candidate& a, const Candidate& b) { return a.id < b.id; });
    const auto x_of = [&](std::uint64_t id) -> const std::vector<double>* {
        const auto found =
            by_id ? std::lower_bound(candidates.begin(), candidates.end(), id,
                                     [](const Candidate& c, std::uint64_t v) { return c.id < v; })
                  : std::find_if(candidates.begin(), candidates.end(),
                                 [&](const Candidate& c) { return c.id == id; });
        return found != candidates.end() && found->id == id ? &found->x : nullptr;
    };
    // A claim below `floor` would become the best; a corrected candidate's real cost is a
    // candidate for the best itself.
    double floor = to_beat;
    std::size_t corrected = 0;
    for (const std::size_t i : order) {
        if (!(rank(i) < floor)) {
            break;  // no claim left that would become the best
        }
        const std::vector<double>* x = x_of(ids[i]);
        if (x == nullptr) {
            break;
        }
        if (!workspace) {
            workspace = std::make_unique<CostWorkspace>(model);
        }
        const CostBreakdown actual = evaluate(model, x->data(), *workspace);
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
