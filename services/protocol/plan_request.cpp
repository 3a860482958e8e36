#include "protocol/plan_request.hpp"

namespace trajswarm::coordinator {

void write_request(ByteWriter& writer, const PlanRequestData& request) {
    writer.write_string(request.request_id);
    writer.write_string(request.client_id);
    writer.write_string(request.scenario_yaml);
    writer.write_string(request.robot_urdf);
    writer.write_f64_vector(request.acceleration_limits);
    writer.write_f64_vector(request.torque_limits);
    writer.write_string(request.algorithm);
    writer.write_u64(request.parameter_names.size());
    for (const std::string& name : request.parameter_names) {
        writer.write_string(name);
    }
    writer.write_f64_vector(request.parameter_values);
    writer.write_u64(request.seed);
    writer.write_u64(request.max_evaluations);
    writer.write_u64(request.max_iterations);
    writer.write_f64(request.max_wall_seconds);
    writer.write_f64(request.target_cost);
    writer.write_u64(request.stall_iterations);
    writer.write_string(request.cancel_token_digest);
}

PlanRequestData read_request(ByteReader& reader) {
    PlanRequestData request;
    request.request_id = reader.read_string();
    request.client_id = reader.read_string();
    request.scenario_yaml = reader.read_string();
    request.robot_urdf = reader.read_string();
    request.acceleration_limits = reader.read_f64_vector();
    request.torque_limits = reader.read_f64_vector();
    request.algorithm = reader.read_string();
    const std::uint64_t names = reader.read_length(8);
    for (std::uint64_t i = 0; i < names; ++i) {
        request.parameter_names.push_back(reader.read_string());
    }
    request.parameter_values = reader.read_f64_vector();
    request.seed = reader.read_u64();
    request.max_evaluations = reader.read_u64();
    request.max_iterations = reader.read_u64();
    request.max_wall_seconds = reader.read_f64();
    request.target_cost = reader.read_f64();
    request.stall_iterations = reader.read_u64();
    request.cancel_token_digest = reader.read_string();
    return request;
}

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size) {
    std::uint64_t hash = 0xcbf29ce484222325ULL;
    for (std::size_t i = 0; i < size; ++i) {
        hash ^= data[i];
        hash *= 0x100000001b3ULL;
    }
    return hash;
}

std::uint64_t request_fingerprint(const PlanRequestData& request) {
    ByteWriter writer;
    write_request(writer, request);
    return fnv1a(writer.bytes().data(), writer.bytes().size());
}

}  // namespace trajswarm::coordinator
