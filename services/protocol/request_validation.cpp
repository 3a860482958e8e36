#include "protocol/request_validation.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "trajswarm/core/document_limits.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace trajswarm::coordinator {
namespace {

// Longest id on the wire (idl/trajswarm.idl ID_MAX; no DDS dependency here).
constexpr std::size_t kMaxRequestIdLength = 64;

void check_count(std::uint64_t value, const char* what, const RequestLimits& limits) {
    if (value > limits.max_count) {
        throw Error(std::string("budget: ") + what + " " + std::to_string(value) +
                    " is absurd (at most " + std::to_string(limits.max_count) + ")");
    }
}

}  // namespace

Budget request_budget(const PlanRequestData& request, const RequestLimits& limits) {
    check_count(request.max_evaluations, "max_evaluations", limits);
    check_count(request.max_iterations, "max_iterations", limits);
    check_count(request.stall_iterations, "stall_iterations", limits);
    return run_budget(request);
}

PlanSessionSpec session_spec(const PlanRequestData& request, const CostModel& model) {
    PlanSessionSpec spec;
    spec.algorithm = request.algorithm;
    spec.seed = request.seed;
    spec.parameters = run_parameters(request);
    spec.bounds = search_bounds(model.path());
    spec.has_path = true;  // as plan() does: a rich path may start with a coarse stage
    spec.path = model.path().spec();
    const Eigen::VectorXd guess = model.path().initial_guess();
    spec.initial_guess.assign(guess.data(), guess.data() + guess.size());
    return spec;
}

ValidatedRequest validate_request(const PlanRequestData& request, const RequestLimits& limits) {
    if (request.request_id.empty()) {
        throw Error("empty request id");
    }
    if (request.request_id.size() > kMaxRequestIdLength) {
        throw Error("request id of " + std::to_string(request.request_id.size()) +
                    " characters (at most " + std::to_string(kMaxRequestIdLength) + ")");
    }
    const std::size_t bytes = request.scenario_yaml.size() + request.robot_urdf.size();
    if (bytes > limits.max_request_bytes) {
        throw Error("oversize scenario: " + std::to_string(bytes) +
                    " bytes of YAML + URDF (the coordinator accepts at most " +
                    std::to_string(limits.max_request_bytes) + ", --max-request-bytes)");
    }
    const char* batch_name = batch_size_parameter(request.algorithm);  // Error if unknown
    const AlgorithmParameters overrides = run_parameters(request);
    const Budget budget = request_budget(request, limits);

    // Before anything allocates a population: the resolved batch size against the cap.
    const AlgorithmParameters resolved = resolve_parameters(request.algorithm, overrides, budget);
    const auto batch = resolved.find(batch_name);
    if (batch != resolved.end() && batch->second > static_cast<double>(limits.max_population)) {
        throw Error(std::string("parameter '") + batch_name + "' = " + number(batch->second) +
                    " exceeds the coordinator's population cap of " +
                    std::to_string(limits.max_population) + " (--max-population)");
    }

    // Before any parser sees them: a deep document would overflow tinyxml's or yaml-cpp's stack.
    DocumentLimits document_limits;
    document_limits.max_bytes = limits.max_request_bytes;
    check_yaml_limits(request.scenario_yaml, document_limits, "scenario YAML");
    check_xml_limits(request.robot_urdf, document_limits, "robot URDF");

    ScenarioSources sources;
    sources.label = "request '" + request.request_id + "'";
    sources.yaml = request.scenario_yaml;
    sources.urdf_xml = request.robot_urdf;
    sources.acceleration_limits = request.acceleration_limits;
    sources.torque_limits = request.torque_limits;
    ValidatedRequest out;
    out.model = std::make_unique<CostModel>(build_scenario(sources));
    // Quotas on what one request may cost the service, before anything is allocated for it.
    const double population = batch != resolved.end() ? batch->second : 1.0;
    const double dimension = out.model->dimension();
    const double work = population * dimension * out.model->samples();
    if (work > static_cast<double>(limits.max_work_per_iteration)) {
        throw Error("quota: work per iteration " + number(work) + " (" + batch_name + " " +
                    number(population) + " x dimension " + number(dimension) + " x samples " +
                    std::to_string(out.model->samples()) + ") exceeds the coordinator's " +
                    std::to_string(limits.max_work_per_iteration));
    }
    const double checkpoint_bytes = population * dimension * 8.0 * 4.0;
    if (checkpoint_bytes > static_cast<double>(limits.max_checkpoint_bytes)) {
        throw Error("quota: checkpoint of about " + number(checkpoint_bytes) +
                    " bytes exceeds the coordinator's " +
                    std::to_string(limits.max_checkpoint_bytes));
    }
    if (population >= 1.0 && static_cast<double>(budget.max_evaluations) / population >
                                 static_cast<double>(limits.max_iterations_recorded)) {
        throw Error("quota: " + std::to_string(budget.max_evaluations) + " evaluations at " +
                    batch_name + " " + number(population) + " would record more than " +
                    std::to_string(limits.max_iterations_recorded) + " iterations");
    }
    out.spec = session_spec(request, *out.model);
    out.spec.budget = budget;
    out.session = std::make_unique<PlanSession>(out.spec);
    return out;
}

}  // namespace trajswarm::coordinator
