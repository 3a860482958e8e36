#include "evaluate_command.hpp"

#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "cost_json.hpp"
#include "trajswarm/core/error.hpp"

namespace trajswarm::cli {
namespace {

struct EvaluateOptions {
    std::string scenario;
    std::string x_file;
    bool initial = false;
};

// Accepts a bare array of numbers, or an object with an "x" array (as in result.json).
std::vector<double> read_decision_vector(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw UsageError("--x: cannot open '" + path + "'");
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        throw UsageError("--x: '" + path + "' is not valid JSON: " + e.what());
    }
    const nlohmann::json* values = &doc;
    if (doc.is_object()) {
        if (!doc.contains("x"))
            throw UsageError("--x: '" + path + "' has no \"x\" array");
        values = &doc["x"];
    }
    if (!values->is_array())
        throw UsageError("--x: '" + path + "' must hold an array of numbers");
    std::vector<double> x;
    for (const auto& v : *values) {
        if (!v.is_number())
            throw UsageError("--x: element " + std::to_string(x.size()) + " is not a number");
        x.push_back(v.get<double>());
    }
    return x;
}

int run_evaluate(const EvaluateOptions& o) {
    const Scenario scenario = load_scenario(o.scenario, robot_search_path());
    const CostModel model(scenario);
    CostWorkspace workspace(model);
    std::vector<double> x;
    if (o.x_file.empty()) {
        const Eigen::VectorXd guess = model.path().initial_guess();
        x.assign(guess.data(), guess.data() + guess.size());
    } else {
        x = read_decision_vector(o.x_file);
    }
    CostBreakdown cost;
    try {
        cost = evaluate_checked(model, x, workspace);
    } catch (const Error& e) {
        throw UsageError(e.what());
    }
    nlohmann::ordered_json out;
    out["scenario"] = scenario.name;
    out["dimension"] = model.dimension();
    out["samples"] = model.samples();
    out["cost"] = breakdown_to_json(cost, scenario.weights);
    std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace

void add_evaluate_command(CLI::App& app, std::function<int()>& action) {
    auto options = std::make_shared<EvaluateOptions>();
    CLI::App* sub = app.add_subcommand("evaluate", "evaluate the cost of one candidate path");
    sub->add_option("--scenario", options->scenario, "scenario YAML file")->required();
    auto* x = sub->add_option("--x", options->x_file,
                              "JSON file: an array of numbers, or an object with an \"x\" array");
    auto* initial = sub->add_flag("--initial", options->initial,
                                  "evaluate the scenario's default initial guess (the default)");
    x->excludes(initial);
    sub->callback([options, &action] { action = [options] { return run_evaluate(*options); }; });
}

}  // namespace trajswarm::cli
