#include "workers/batch_triage.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

namespace trajswarm::worker {

std::string check_batch_shape(const trajswarm_idl::CandidateBatch& batch, const CostModel& model) {
    const std::uint64_t dimension = batch.dimension();
    if (dimension != static_cast<std::uint64_t>(model.dimension())) {
        return "dimension " + std::to_string(dimension) + ", the problem's is " +
               std::to_string(model.dimension());
    }
    const std::uint64_t values = batch.values().size();
    const std::uint64_t candidates = batch.candidate_ids().size();
    // Division, not candidates * dimension: a forged size cannot overflow.
    if (values % dimension != 0 || values / dimension != candidates) {
        return std::to_string(values) + " values for " + std::to_string(candidates) +
               " candidates of dimension " + std::to_string(dimension);
    }
    // The cost's hot path does not check its input: a NaN reaches index computations, a weight
    // <= 0 makes it throw. The optimisers keep candidates inside the bounds (reflection, whose
    // rounding the tolerance absorbs).
    const auto& lower = model.path().lower_bounds();
    const auto& upper = model.path().upper_bounds();
    for (std::size_t i = 0; i < batch.values().size(); ++i) {
        const double value = batch.values()[i];
        const auto d = static_cast<Eigen::Index>(i % dimension);
        const double tolerance = kBoundsTolerance * (upper[d] - lower[d]);
        if (!std::isfinite(value) || value < lower[d] - tolerance || value > upper[d] + tolerance) {
            return "value " + std::to_string(d) + " of candidate " +
                   std::to_string(batch.candidate_ids()[i / dimension]) + " (" +
                   std::to_string(value) + ") is " +
                   (std::isfinite(value) ? "outside its bounds [" + std::to_string(lower[d]) +
                                               ", " + std::to_string(upper[d]) + "]"
                                         : std::string("not finite"));
        }
    }
    return {};
}

BatchDecision triage_batch(const trajswarm_idl::CandidateBatch& batch, const std::string& worker_id,
                           const CachedProblem* cached) {
    if (!batch.assigned_worker().empty() && batch.assigned_worker() != worker_id) {
        return {BatchAction::kNotAssigned, "assigned to '" + batch.assigned_worker() + "'"};
    }
    if (cached == nullptr) {
        return {BatchAction::kWaitForProblem, "no Problem for this request yet"};
    }
    if (batch.problem_revision() > cached->revision) {
        return {BatchAction::kWaitForProblem,
                "Problem revision " + std::to_string(cached->revision) + " cached, batch is for " +
                    std::to_string(batch.problem_revision())};
    }
    if (batch.problem_revision() < cached->revision) {
        return {BatchAction::kStale,
                "batch is for revision " + std::to_string(batch.problem_revision()) +
                    ", the current Problem is revision " + std::to_string(cached->revision)};
    }
    if (!cached->ok()) {
        return {BatchAction::kProblemFailed, "its Problem could not be built: " + cached->error};
    }
    std::string shape = check_batch_shape(batch, *cached->model);
    if (!shape.empty())
        return {BatchAction::kMalformed, std::move(shape)};
    return {BatchAction::kEvaluate, {}};
}

const char* to_string(BatchAction action) {
    switch (action) {
        case BatchAction::kEvaluate:
            return "evaluate";
        case BatchAction::kNotAssigned:
            return "not assigned to this worker";
        case BatchAction::kWaitForProblem:
            return "wait for its Problem";
        case BatchAction::kStale:
            return "stale revision";
        case BatchAction::kProblemFailed:
            return "problem failed to build";
        case BatchAction::kMalformed:
            return "malformed";
    }
    return "?";
}

}  // namespace trajswarm::worker
