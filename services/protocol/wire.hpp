#pragma once
// Conversions between the wire types (idl/trajswarm.idl) and the core's plain data, shared by the
// coordinator and the clients. Untrusted messages are checked here (parallel sequence lengths).
#include <cstdint>
#include <string>
#include <vector>

#include <trajswarm_idl/trajswarm.h>

#include "protocol/plan_request.hpp"
#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/plan_session.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

namespace trajswarm::coordinator {

PlanRequestData from_wire(const trajswarm_idl::PlanRequest& request);
trajswarm_idl::PlanRequest to_wire(const PlanRequestData& request);

// Every field of the list (trajswarm/problem/cost_breakdown_fields.hpp); the torque fields
// outside it stay on the worker. Counts travel as unsigned long.
trajswarm_idl::CostBreakdown to_wire(const CostBreakdown& breakdown);
CostBreakdown from_wire(const trajswarm_idl::CostBreakdown& breakdown);

// The results of an EvaluationBatch in message order. Returns false (and says why) unless there
// are as many costs as candidate_ids.
bool evaluation_results(const trajswarm_idl::EvaluationBatch& evaluation,
                        std::vector<CostBreakdown>& results, std::string& problem);

// The coordinator rejects a second request that reuses an id with this reason prefix, on the
// original's status instance (client_id tells whose request it answers), then writes the
// original's status again. Readers following the original skip such statuses.
inline constexpr char kDuplicateReasonPrefix[] = "duplicate request id";
bool is_duplicate_rejection(const trajswarm_idl::PlanStatus& status);

// "RECEIVED", "ACCEPTED", ... (the IDL enumerator names).
const char* state_name(trajswarm_idl::PlanState state);
bool is_terminal(trajswarm_idl::PlanState state);

// The best trajectory message: decision, cost and breakdown, the exported timed rows (t, q,
// tool position, quaternion w x y z) and the NURBS definition of the path.
trajswarm_idl::BestTrajectory best_trajectory_message(const std::string& request_id,
                                                      std::uint64_t iteration,
                                                      std::uint64_t evaluations, double cost,
                                                      const CostBreakdown& breakdown,
                                                      const std::vector<double>& decision,
                                                      const ExportedTrajectory& trajectory);

// The summary of a (finished) session.
trajswarm_idl::PlanSummary summary_of(const PlanSession& session, double wall_seconds,
                                      double evaluation_seconds, std::uint32_t worker_threads);

// The optimiser history of a summary (iteration numbers are index + 1). Throws Error if the
// parallel sequences differ in length.
std::vector<IterationRecord> history_of(const trajswarm_idl::PlanSummary& summary);

// Inverse of to_string(StopReason); StopReason::none for an unknown name.
StopReason stop_reason_from_string(const std::string& name);

}  // namespace trajswarm::coordinator
