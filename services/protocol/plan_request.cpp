#include "protocol/plan_request.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "trajswarm/core/error.hpp"
#include "trajswarm/core/snapshot_archive.hpp"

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

void request_fields(SnapshotArchive& archive, PlanRequestData& request) {
    archive.field(request.request_id);
    archive.field(request.client_id);
    archive.field(request.scenario_yaml);
    archive.field(request.robot_urdf);
    archive.field(request.acceleration_limits);
    archive.field(request.torque_limits);
    archive.field(request.algorithm);
    archive.sequence(request.parameter_names, 8,
                     [&archive](std::string& name) { archive.field(name); });
    archive.field(request.parameter_values);
    archive.field(request.seed);
    archive.field(request.max_evaluations);
    archive.field(request.max_iterations);
    archive.field(request.max_wall_seconds);
    archive.field(request.target_cost);
    archive.field(request.stall_iterations);
    archive.field(request.cancel_token_digest);
}

void write_request(ByteWriter& writer, const PlanRequestData& request) {
    SnapshotArchive archive(writer);
    // A writing archive only reads the fields (snapshot_archive.hpp).
    request_fields(archive, const_cast<PlanRequestData&>(request));
}

PlanRequestData read_request(ByteReader& reader) {
    PlanRequestData request;
    SnapshotArchive archive(reader);
    request_fields(archive, request);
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
