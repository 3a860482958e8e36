#pragma once
// What a worker does with a received CandidateBatch, decided before any evaluation: not ours,
// wait for its Problem, drop it (stale revision, unbuildable problem, malformed), or evaluate it.
// Transport-free so that every rule is unit-tested.
#include <string>

#include <trajswarm_idl/trajswarm.h>

#include "workers/cached_problem.hpp"

namespace trajswarm::worker {

enum class BatchAction {
    kEvaluate,
    kNotAssigned,     // assigned to another worker: ignore silently
    kWaitForProblem,  // no Problem of that request yet, or an older revision than the batch's
    kStale,           // the batch is for an older revision than the cached Problem
    kProblemFailed,   // the Problem of that revision could not be built
    kMalformed,       // sizes or values do not fit the problem
};

struct BatchDecision {
    BatchAction action = BatchAction::kEvaluate;
    std::string reason;  // for the log; empty for kEvaluate
};

// `cached` is the cache entry for batch.request_id(), or null if there is none.
BatchDecision triage_batch(const trajswarm_idl::CandidateBatch& batch, const std::string& worker_id,
                           const CachedProblem* cached);

// Relative slack (of each bound's range) allowed outside the path model's bounds.
constexpr double kBoundsTolerance = 1e-9;

// Empty if the batch fits `model`: dimension == model.dimension(), values.size() ==
// candidate_ids.size() * dimension, every value finite and within the path model's bounds (up to
// kBoundsTolerance). Otherwise what is wrong.
std::string check_batch_shape(const trajswarm_idl::CandidateBatch& batch, const CostModel& model);

const char* to_string(BatchAction action);

}  // namespace trajswarm::worker
