#include "protocol/plan_request.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "trajswarm/core/error.hpp"

namespace trajswarm::coordinator {

std::string number(double value) {
    std::ostringstream out;
    out.precision(17);
    out << value;
    return out.str();
}

AlgorithmParameters run_parameters(const PlanRequestData& request) {
    if (request.parameter_names.size() != request.parameter_values.size()) {
        throw Error("parameters: " + std::to_string(request.parameter_names.size()) +
                    " names but " + std::to_string(request.parameter_values.size()) + " values");
    }
    AlgorithmParameters overrides;
    for (std::size_t i = 0; i < request.parameter_names.size(); ++i) {
        if (!overrides.emplace(request.parameter_names[i], request.parameter_values[i]).second) {
            throw Error("parameters: '" + request.parameter_names[i] + "' is given twice");
        }
    }
    return overrides;
}

Budget run_budget(const PlanRequestData& request) {
    Budget budget;
    budget.max_evaluations =
        request.max_evaluations == 0 ? kDefaultPlanEvaluations : request.max_evaluations;
    budget.max_iterations = request.max_iterations;
    budget.stall_iterations = request.stall_iterations;
    if (std::isnan(request.max_wall_seconds) || request.max_wall_seconds < 0.0) {
        throw Error("budget: max_wall_seconds must be >= 0 (0 = no limit), got " +
                    number(request.max_wall_seconds));
    }
    budget.max_wall_seconds = request.max_wall_seconds;
    if (!std::isfinite(request.target_cost)) {
        throw Error("budget: target_cost must be finite (0 = no target), got " +
                    number(request.target_cost));
    }
    budget.target_cost =
        request.target_cost > 0.0 ? request.target_cost : -std::numeric_limits<double>::infinity();
    return budget;
}

RunRequest run_request(const PlanRequestData& request) {
    RunRequest run;
    run.algorithm = request.algorithm;
    run.seed = request.seed;
    run.parameters = run_parameters(request);
    run.budget = run_budget(request);
    return run;
}

void set_run_request(PlanRequestData& request, const RunRequest& run) {
    request.algorithm = run.algorithm;
    request.parameter_names.clear();
    request.parameter_values.clear();
    for (const auto& [name, value] : run.parameters) {
        request.parameter_names.push_back(name);
        request.parameter_values.push_back(value);
    }
    request.seed = run.seed;
    request.max_evaluations = run.budget.max_evaluations;
    request.max_iterations = run.budget.max_iterations;
    request.max_wall_seconds = run.budget.max_wall_seconds;
    request.target_cost = std::isfinite(run.budget.target_cost) ? run.budget.target_cost : 0.0;
    request.stall_iterations = run.budget.stall_iterations;
}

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
