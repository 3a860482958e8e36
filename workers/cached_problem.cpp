#include "workers/cached_problem.hpp"

#include <chrono>
#include <exception>
#include <utility>

#include "trajswarm/core/document_limits.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace trajswarm::worker {

std::shared_ptr<CachedProblem> build_cached_problem(const trajswarm_idl::Problem& problem,
                                                    std::size_t threads) {
    const auto started = std::chrono::steady_clock::now();
    auto cached = std::make_shared<CachedProblem>();
    cached->request_id = problem.request_id();
    cached->revision = problem.revision();
    try {
        // A Problem comes off the wire: no parser may see a document deeper than the limits.
        DocumentLimits limits;
        check_yaml_limits(problem.scenario_yaml(), limits, "scenario YAML");
        check_xml_limits(problem.robot_urdf(), limits, "robot URDF");
        const Scenario scenario = build_scenario(ScenarioSources{
            "request " + problem.request_id(), problem.scenario_yaml(), problem.robot_urdf(),
            problem.acceleration_limits(), problem.torque_limits()});
        auto model = std::make_unique<CostModel>(scenario);
        if (static_cast<std::uint64_t>(model->dimension()) != problem.dimension()) {
            cached->error = "Problem.dimension is " + std::to_string(problem.dimension()) +
                            " but the scenario's decision vector has " +
                            std::to_string(model->dimension()) + " values";
        } else {
            cached->workspaces.reserve(threads);
            for (std::size_t k = 0; k < threads; ++k)
                cached->workspaces.push_back(std::make_unique<CostWorkspace>(*model));
            cached->model = std::move(model);
        }
    } catch (const std::exception& e) {
        // Any failure (validation Error, parser exception, allocation) leaves the worker serving.
        cached->error = e.what();
    }
    if (!cached->ok())
        cached->workspaces.clear();
    cached->build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return cached;
}

}  // namespace trajswarm::worker
