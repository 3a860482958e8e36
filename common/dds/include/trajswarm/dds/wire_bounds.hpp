#pragma once
// The bounds of idl/trajswarm.idl (its *_MAX constants), checked on every sample a process
// receives or writes. Sequences carry their bound in the IDL; strings cannot (fastddsgen 2.3 maps
// `string<N>` to an inline N-byte array), so these checks are where string bounds live.
#include <string>

#include <trajswarm_idl/trajswarm.h>

namespace trajswarm::dds {

// Empty if `sample` is within every bound of its type, else what is not (e.g. "request_id: 300
// characters, at most 64").
std::string bound_violation(const trajswarm_idl::PlanRequest& sample);
std::string bound_violation(const trajswarm_idl::PlanStatus& sample);
std::string bound_violation(const trajswarm_idl::Problem& sample);
std::string bound_violation(const trajswarm_idl::CandidateBatch& sample);
std::string bound_violation(const trajswarm_idl::EvaluationBatch& sample);
std::string bound_violation(const trajswarm_idl::Progress& sample);
std::string bound_violation(const trajswarm_idl::BestTrajectory& sample);
std::string bound_violation(const trajswarm_idl::CancelRequest& sample);
std::string bound_violation(const trajswarm_idl::WorkerStatus& sample);

// `text` cut to at most `bound` bytes (for reasons built from error messages).
std::string truncated(std::string text, std::size_t bound);

}  // namespace trajswarm::dds
