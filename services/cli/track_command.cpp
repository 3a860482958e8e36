#include "track_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "trajswarm/control/computed_torque.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_torques.hpp"

namespace trajswarm::cli {
namespace {

namespace fs = std::filesystem;

struct TrackArguments {
    bool payload_from_scenario = true;  // false once a --payload-* option is given
    std::string result_dir;
    std::string scenario;
    std::string out_dir;
    std::string kp = "100,100,100,100,100,100";  // wn = 10 rad/s, critically damped
    std::string kv = "20,20,20,20,20,20";
    double payload_mass = 15.0;  // the KR 15's rated payload
    std::string payload_com = "0,0,0.1";
    std::string payload_inertia = "0.06,0.06,0.06";  // solid sphere, 15 kg, radius 0.1 m
    TrackingOptions tracking;
    std::string criterion = "itae";
    std::string tune = "none";
    TuningOptions tuning;
};

std::vector<TrajectoryRow> read_trajectory_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw UsageError("--result: cannot open '" + path + "'");
    std::string line;
    if (!std::getline(in, line))
        throw UsageError("'" + path + "' is empty");
    std::map<std::string, int> column;
    {
        std::stringstream header(line);
        std::string name;
        for (int i = 0; std::getline(header, name, ','); ++i)
            column[name] = i;
    }
    std::vector<std::string> needed{"t"};
    for (const char* prefix : {"q", "qd", "qdd"})
        for (int j = 1; j <= 6; ++j)
            needed.push_back(prefix + std::to_string(j));
    for (const std::string& name : needed) {
        if (!column.count(name))
            throw UsageError("'" + path + "' has no column '" + name + "'");
    }
    std::vector<TrajectoryRow> rows;
    std::vector<double> values;
    for (int line_number = 2; std::getline(in, line); ++line_number) {
        if (line.empty())
            continue;
        values.clear();
        std::stringstream fields(line);
        std::string field;
        while (std::getline(fields, field, ',')) {
            char* end = nullptr;
            const double v = std::strtod(field.c_str(), &end);
            if (end == field.c_str() || !std::isfinite(v))
                throw UsageError("'" + path + "' line " + std::to_string(line_number) + ": '" +
                                 field + "' is not a finite number");
            values.push_back(v);
        }
        if (values.size() != column.size())
            throw UsageError("'" + path + "' line " + std::to_string(line_number) + ": " +
                             std::to_string(values.size()) + " fields, header has " +
                             std::to_string(column.size()));
        TrajectoryRow row;
        row.t = values[column["t"]];
        for (int j = 0; j < 6; ++j) {
            row.q[j] = values[column["q" + std::to_string(j + 1)]];
            row.qd[j] = values[column["qd" + std::to_string(j + 1)]];
            row.qdd[j] = values[column["qdd" + std::to_string(j + 1)]];
        }
        rows.push_back(row);
    }
    return rows;
}

std::string scenario_from_result(const std::string& dir) {
    const fs::path result = fs::path(dir) / "result.json";
    std::ifstream in(result);
    if (!in)
        throw UsageError("--result: '" + dir + "' has no result.json; give --scenario FILE");
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        throw UsageError("'" + result.string() + "' is not valid JSON: " + e.what());
    }
    const std::string file = doc.value("scenario_file", std::string());
    if (file.empty() || !fs::is_regular_file(file))
        throw UsageError("'" + result.string() + "' names no readable scenario file ('" + file +
                         "'); give --scenario FILE");
    return file;
}

nlohmann::ordered_json number(double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json run_json(const Gains& gains, const TrackingMetrics& m, double cost) {
    nlohmann::ordered_json j;
    j["gains"] = {{"kp", gains.kp}, {"kv", gains.kv}};
    j["rms_error_rad"] = m.rms_error_rad;
    j["max_error_rad"] = m.max_error_rad;
    j["max_torque_ratio"] = m.max_torque_ratio;
    j["saturated_fraction"] = m.saturated_fraction;
    j["itae"] = m.itae;
    j["ise"] = m.ise;
    j["criterion_value"] = m.criterion;
    j["tuning_cost"] = number(cost);
    j["rms_error_per_joint_rad"] = m.rms_error_per_joint;
    j["max_error_per_joint_rad"] = m.max_error_per_joint;
    j["peak_torque_ratio_per_joint"] = m.peak_torque_ratio_per_joint;
    return j;
}

void write_tracking_csv(const fs::path& path, const TrackingRun& run, int n) {
    std::ofstream out(path, std::ios::trunc);
    out << "t";
    for (const char* prefix : {"q", "q_d", "e", "tau"})
        for (int j = 1; j <= n; ++j)
            out << "," << prefix << j;
    out << "\n";
    char number_text[32];
    for (const std::vector<double>& sample : run.samples) {
        for (std::size_t i = 0; i < sample.size(); ++i) {
            std::snprintf(number_text, sizeof number_text, "%.17g", sample[i]);
            out << (i ? "," : "") << number_text;
        }
        out << "\n";
    }
    out.close();
    if (!out)
        throw UsageError("cannot write '" + path.string() + "'");
}

int run_track(TrackArguments a) {
    std::error_code ec;
    if (!fs::is_directory(a.result_dir, ec))
        throw UsageError("--result: '" + a.result_dir + "' is not a directory");
    const std::string trajectory_file = (fs::path(a.result_dir) / "trajectory.csv").string();
    if (!fs::is_regular_file(trajectory_file, ec))
        throw UsageError("--result: '" + a.result_dir + "' has no trajectory.csv");
    if (a.tune != "none" && a.tune != "ga")
        throw UsageError("--tune: '" + a.tune + "' is neither 'none' nor 'ga'");
    Gains baseline;
    baseline.kp = parse_number_list(a.kp, 6, "--kp");
    baseline.kv = parse_number_list(a.kv, 6, "--kv");
    validate_gains(baseline, 6);
    Payload payload;
    payload.mass = a.payload_mass;
    const auto com = parse_number_list(a.payload_com, 3, "--payload-com");
    payload.centre_of_mass = Eigen::Vector3d(com[0], com[1], com[2]);
    const auto inertia = parse_number_list(a.payload_inertia, 3, "--payload-inertia");
    payload.inertia = Eigen::Vector3d(inertia[0], inertia[1], inertia[2]).asDiagonal();
    validate_payload(payload);
    a.tracking.criterion = parse_tracking_criterion(a.criterion);
    validate_tracking_options(a.tracking);
    if (a.tune == "ga")
        validate_tuning_options(a.tuning);

    const std::string scenario_file =
        a.scenario.empty() ? scenario_from_result(a.result_dir) : a.scenario;
    const Scenario scenario = load_scenario(scenario_file, robot_search_path());
    if (scenario.has_tool && a.payload_from_scenario) {
        // The scenario's tool says what the arm carries; the --payload-* options override it.
        payload = tip_payload(scenario);
    }
    if (!scenario.robot.has_torque_limits())
        throw UsageError("the robot of '" + scenario_file +
                         "' has no torque limits (`torque_limits:` in its robot.limits file)");
    DesiredTrajectory desired(read_trajectory_csv(trajectory_file));
    spdlog::info("track: {} rows over {:.3f} s from {}, robot of {}, payload {} kg",
                 desired.rows().size(), desired.end_time() - desired.start_time(), trajectory_file,
                 scenario_file, payload.mass);
    const TrackingSimulation simulation(scenario.robot, payload, desired, a.tracking);
    const double dt = 1.0 / a.tracking.rate_hz;

    const TrackingRun baseline_run = simulation.run(baseline, true);
    const double baseline_cost = tuning_cost(baseline_run.metrics, baseline, dt, a.tuning);
    spdlog::info(
        "track: baseline rms {:.3g} rad, max {:.3g} rad, peak torque ratio {:.3f}, {} {:.4g}",
        baseline_run.metrics.rms_error_rad, baseline_run.metrics.max_error_rad,
        baseline_run.metrics.max_torque_ratio, a.criterion, baseline_run.metrics.criterion);

    nlohmann::ordered_json out;
    Gains gains = baseline;
    TrackingRun final_run;
    double final_cost = baseline_cost;
    nlohmann::ordered_json tuning = nullptr;
    if (a.tune == "ga") {
        spdlog::info(
            "track: tuning with the GA, population {}, {} generations, seed {}, {} thread(s)",
            a.tuning.population, a.tuning.generations, a.tuning.seed, a.tuning.threads);
        const TuningResult tuned = tune_gains_ga(simulation, baseline, a.tuning);
        gains = tuned.gains;
        final_run = simulation.run(gains, true);
        final_cost = tuning_cost(final_run.metrics, gains, dt, a.tuning);
        spdlog::info(
            "track: tuned rms {:.3g} rad, max {:.3g} rad, peak torque ratio {:.3f}, {} {:.4g} "
            "(baseline {:.4g}), {} evaluations",
            final_run.metrics.rms_error_rad, final_run.metrics.max_error_rad,
            final_run.metrics.max_torque_ratio, a.criterion, final_run.metrics.criterion,
            baseline_run.metrics.criterion, tuned.evaluations);
        tuning = {{"algorithm", "ga"},
                  {"population", a.tuning.population},
                  {"generations", tuned.generations},
                  {"seed", a.tuning.seed},
                  {"evaluations", tuned.evaluations},
                  {"wn_bounds_rad_s", {a.tuning.wn_min, a.tuning.wn_max}},
                  {"zeta_bounds", {a.tuning.zeta_min, a.tuning.zeta_max}},
                  {"stability_margin", a.tuning.stability_margin},
                  {"saturation_weight", a.tuning.saturation_weight},
                  {"cost", number(tuned.cost)},
                  {"baseline_cost", number(tuned.baseline_cost)}};
    } else {
        final_run = baseline_run;
    }

    out = run_json(gains, final_run.metrics, final_cost);
    out["tuned"] = a.tune == "ga";
    out["criterion"] = a.criterion;
    out["baseline"] = run_json(baseline, baseline_run.metrics, baseline_cost);
    out["tuning"] = tuning;
    // What the planned trajectory itself asks of the motors (true model, no tracking error).
    const TrajectoryTorques planned = trajectory_torques(simulation.plant(), desired.rows());
    out["planned_torques"] = {{"peak_abs_nm", planned.peak_abs},
                              {"peak_ratio", planned.peak_ratio},
                              {"max_ratio", planned.max_ratio},
                              {"max_ratio_joint", planned.max_ratio_joint + 1},
                              {"max_ratio_time_s", planned.max_ratio_time},
                              {"within_limits", planned.within_limits}};
    out["trajectory_file"] = trajectory_file;
    out["scenario_file"] = scenario_file;
    out["simulation"] = {{"integrator", "rk4"},
                         {"rate_hz", a.tracking.rate_hz},
                         {"steps", final_run.metrics.steps},
                         {"settle_s", a.tracking.settle_s},
                         {"payload_mass_kg", payload.mass},
                         {"payload_com_m", com},
                         {"payload_inertia_kg_m2", inertia},
                         {"payload_error_percent", a.tracking.payload_error_percent},
                         {"inertia_error_percent", a.tracking.inertia_error_percent},
                         {"noise_q_rad", a.tracking.noise_q_rad},
                         {"noise_qd_rad_s", a.tracking.noise_qd_rad_s},
                         {"noise_seed", a.tracking.seed},
                         {"torque_limits_nm", simulation.plant().torque_limits()}};

    const std::string out_dir = a.out_dir.empty() ? a.result_dir : a.out_dir;
    fs::create_directories(out_dir, ec);
    if (!fs::is_directory(out_dir, ec))
        throw UsageError("--out: cannot create '" + out_dir + "'");
    write_tracking_csv(fs::path(out_dir) / "tracking.csv", final_run, 6);
    if (a.tune == "ga")  // the baseline's run too, for the plots
        write_tracking_csv(fs::path(out_dir) / "tracking_baseline.csv", baseline_run, 6);
    {
        std::ofstream json(fs::path(out_dir) / "tracking.json", std::ios::trunc);
        json << out.dump(2) << "\n";
        json.close();
        if (!json)
            throw UsageError("cannot write '" + (fs::path(out_dir) / "tracking.json").string() +
                             "'");
    }
    spdlog::info("track: wrote {}/tracking.csv and tracking.json", out_dir);
    return 0;
}

}  // namespace

void add_track_command(CLI::App& app, std::function<int()>& action) {
    auto a = std::make_shared<TrackArguments>();
    CLI::App* sub = app.add_subcommand(
        "track", "simulate computed-torque tracking of a result's trajectory (tracking.csv/json)");
    sub->add_option("--result", a->result_dir, "result directory written by `trajswarm plan --out`")
        ->required();
    sub->add_option("--scenario", a->scenario,
                    "scenario YAML naming the robot (default: result.json's scenario_file)");
    sub->add_option("--out", a->out_dir, "folder for tracking.csv/json (default: the result dir)");
    sub->add_option("--kp", a->kp, "baseline Kp per joint, 6 values (1/s^2)")
        ->capture_default_str();
    sub->add_option("--kv", a->kv, "baseline Kv per joint, 6 values (1/s)")->capture_default_str();
    sub->add_option("--payload-mass", a->payload_mass,
                    "payload mass (kg; default: the scenario tool's payload if it has a tool)")
        ->capture_default_str();
    sub->add_option("--payload-com", a->payload_com,
                    "payload centre of mass in the flange frame (m)")
        ->capture_default_str();
    sub->add_option("--payload-inertia", a->payload_inertia,
                    "payload principal inertias ixx,iyy,izz about its centre of mass (kg m^2)")
        ->capture_default_str();
    sub->add_option("--payload-error", a->tracking.payload_error_percent,
                    "controller's payload mass/inertia error (%)")
        ->capture_default_str();
    sub->add_option("--inertia-error", a->tracking.inertia_error_percent,
                    "controller's link mass/inertia error (%)")
        ->capture_default_str();
    sub->add_option("--noise-q", a->tracking.noise_q_rad, "joint angle noise, std dev (rad)")
        ->capture_default_str();
    sub->add_option("--noise-qd", a->tracking.noise_qd_rad_s,
                    "joint velocity noise, std dev (rad/s)")
        ->capture_default_str();
    sub->add_option("--seed", a->tracking.seed, "noise seed")->capture_default_str();
    sub->add_option("--rate", a->tracking.rate_hz, "RK4 steps per second (>= 1000)")
        ->capture_default_str();
    sub->add_option("--settle", a->tracking.settle_s, "simulated time after the end (s)")
        ->capture_default_str();
    sub->add_option("--criterion", a->criterion, "itae or ise")->capture_default_str();
    sub->add_option("--tune", a->tune, "none, or ga to tune the gains")->capture_default_str();
    sub->add_option("--population", a->tuning.population, "GA population")->capture_default_str();
    sub->add_option("--generations", a->tuning.generations, "GA generations")
        ->capture_default_str();
    sub->add_option("--tune-seed", a->tuning.seed, "GA seed")->capture_default_str();
    sub->add_option("--threads", a->tuning.threads, "evaluation threads")->capture_default_str();
    sub->add_option("--wn-min", a->tuning.wn_min, "lower bound of each joint's wn (rad/s)")
        ->capture_default_str();
    sub->add_option("--wn-max", a->tuning.wn_max, "upper bound of each joint's wn (rad/s)")
        ->capture_default_str();
    sub->add_option("--stability-margin", a->tuning.stability_margin,
                    "held-loop spectral radius must be <= 1 - margin")
        ->capture_default_str();
    sub->add_option("--saturation-weight", a->tuning.saturation_weight,
                    "cost x (1 + weight x saturated fraction)")
        ->capture_default_str();
    sub->callback([a, sub, &action] {
        a->payload_from_scenario = sub->count("--payload-mass") + sub->count("--payload-com") +
                                       sub->count("--payload-inertia") ==
                                   0;
        action = [a] { return run_track(*a); };
    });
}

}  // namespace trajswarm::cli
