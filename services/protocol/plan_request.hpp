#pragma once
// A plan request as plain data: the coordinator's transport-free logic (validation, checkpoints)
// works on this mirror of trajswarm_idl::PlanRequest, so it is testable without DDS.
#include <cstdint>
#include <string>
#include <vector>

#include "trajswarm/core/byte_stream.hpp"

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

void write_request(ByteWriter& writer, const PlanRequestData& request);
PlanRequestData read_request(ByteReader& reader);

// FNV-1a over the serialised request (every field, client id included): a request delivered
// twice (TRANSIENT_LOCAL re-delivery, coordinator restart) has the same fingerprint, a different
// request re-using the id has another.
std::uint64_t request_fingerprint(const PlanRequestData& request);

// 64-bit FNV-1a of bytes.
std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size);

}  // namespace trajswarm::coordinator
