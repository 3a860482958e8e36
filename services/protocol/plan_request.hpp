#pragma once
// A plan request as plain data: the coordinator's transport-free logic (validation, checkpoints)
// works on this mirror of trajswarm_idl::PlanRequest, so it is testable without DDS. Its run
// fields keep the wire's conventions (0 = default or none, see below); run_request() and
// set_run_request() are the one conversion to and from the core's RunRequest.
#include <cstdint>
#include <string>
#include <vector>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/snapshot_archive.hpp"
#include "trajswarm/planning/run_request.hpp"

namespace trajswarm::coordinator {

struct PlanRequestData {
    std::string request_id;
    std::string client_id;
    std::string scenario_yaml;
    std::string robot_urdf;
    std::vector<double> acceleration_limits;  // empty: from the scenario's robot model
    std::vector<double> torque_limits;        // N m; empty: the URDF's effort limits
    std::string algorithm;
    std::vector<std::string> parameter_names;  // parallel to parameter_values
    std::vector<double> parameter_values;
    std::uint64_t seed = 0;
    std::uint64_t max_evaluations = 0;  // 0: the planner's default budget
    std::uint64_t max_iterations = 0;   // 0: no limit
    double max_wall_seconds = 0.0;      // 0 or +inf: no limit
    double target_cost = 0.0;           // stop once best <= this, if > 0
    std::uint64_t stall_iterations = 0;
    // Hex SHA-256 of the client's cancel token (protocol/cancel_token.hpp); empty: only the
    // submitting participant may cancel.
    std::string cancel_token_digest;
};

// The run a request asks for, in RunRequest's conventions: max_evaluations 0 means the planner's
// default (20,000); max_iterations, stall_iterations 0 and max_wall_seconds 0 or +inf mean no
// limit of that kind; target_cost <= 0 means no target (-inf). Throws Error for mismatched or
// repeated parameter names, a NaN or negative wall time or a non-finite target.
RunRequest run_request(const PlanRequestData& request);
// Its two checked parts: the parameter overrides and the budget.
AlgorithmParameters run_parameters(const PlanRequestData& request);
Budget run_budget(const PlanRequestData& request);
// The reverse, what a client puts on the wire: the budget's -inf target becomes 0 (a target
// <= 0 is none either way); max_evaluations 0 would mean the default, not unlimited.
void set_run_request(PlanRequestData& request, const RunRequest& run);

// A value as errors print it: 17 significant digits, so the number the user sent is recognisable.
std::string number(double value);

// The request's fields, listed once for both directions (core/snapshot_archive.hpp): what
// write_request and read_request write and read, for records that embed a request.
void request_fields(SnapshotArchive& archive, PlanRequestData& request);

void write_request(ByteWriter& writer, const PlanRequestData& request);
PlanRequestData read_request(ByteReader& reader);

// FNV-1a over the serialised request (every field, client id included): a request delivered
// twice (TRANSIENT_LOCAL re-delivery, coordinator restart) has the same fingerprint, a different
// request re-using the id has another.
std::uint64_t request_fingerprint(const PlanRequestData& request);

// 64-bit FNV-1a of bytes.
std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size);

}  // namespace trajswarm::coordinator
