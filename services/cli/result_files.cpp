#include "result_files.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_common.hpp"
#include "cost_json.hpp"
#include "trajswarm/problem/trajectory_torques.hpp"

namespace trajswarm::cli {
namespace {

// JSON has no infinity or NaN: report them as null.
nlohmann::ordered_json number(double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json budget_json(const Budget& b) {
    nlohmann::ordered_json j;
    j["max_evaluations"] = b.max_evaluations;
    j["max_iterations"] = b.max_iterations;
    j["max_wall_seconds"] = number(b.max_wall_seconds);
    j["stall_iterations"] = b.stall_iterations;
    j["target_cost"] = number(b.target_cost);
    return j;
}

nlohmann::ordered_json nurbs_json(const NurbsCurve& curve) {
    nlohmann::ordered_json j;
    j["degree"] = curve.degree();
    j["knots"] = curve.knots();
    nlohmann::ordered_json points = nlohmann::ordered_json::array();
    for (const Eigen::Vector3d& p : curve.control_points()) {
        points.push_back({p.x(), p.y(), p.z()});
    }
    j["control_points"] = points;
    j["weights"] = curve.weights();
    return j;
}

void write_file(const std::filesystem::path& path, const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << content;
    out.close();
    if (!out) {
        throw UsageError("cannot write '" + path.string() + "'");
    }
}

}  // namespace

void prepare_output_directory(const std::string& directory) {
    if (directory.empty()) {
        throw UsageError("--out: empty directory name");
    }
    const std::filesystem::path path(directory);
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec || !std::filesystem::is_directory(path)) {
        throw UsageError("--out: cannot create directory '" + directory +
                         "': " + (ec ? ec.message() : std::string("not a directory")));
    }
    // Permissions alone do not tell (root, read-only mounts): try to create a file.
    const std::filesystem::path probe = path / ".trajswarm_write_probe";
    {
        std::ofstream out(probe);
        if (!out) {
            throw UsageError("--out: directory '" + directory +
                             "' is not writable: " + std::strerror(errno));
        }
    }
    std::filesystem::remove(probe, ec);
}

namespace {

// Names in chain order, radians; null for an unbounded position limit.
nlohmann::ordered_json joint_limits_json(const Scenario& scenario) {
    nlohmann::ordered_json lower = nlohmann::ordered_json::array();
    nlohmann::ordered_json upper = nlohmann::ordered_json::array();
    nlohmann::ordered_json velocity = nlohmann::ordered_json::array();
    nlohmann::ordered_json acceleration = nlohmann::ordered_json::array();
    for (const JointLimits& l : scenario.robot.limits()) {
        lower.push_back(number(l.lower));
        upper.push_back(number(l.upper));
        velocity.push_back(l.velocity);
        acceleration.push_back(l.acceleration);
    }
    const ScenarioSources& s = scenario.sources;
    const std::string source = s.acceleration_limits.empty() ? "2 x velocity limit (no limits file)"
                               : s.limits_file.empty()
                                   ? "the request's acceleration_limits"
                                   : std::filesystem::path(s.limits_file).filename().string();
    return {{"names", scenario.robot.joint_names()},
            {"lower_rad", lower},
            {"upper_rad", upper},
            {"velocity_rad_s", velocity},
            {"acceleration_rad_s2", acceleration},
            {"acceleration_source", source}};
}

}  // namespace

nlohmann::ordered_json result_json(const Scenario& scenario, const std::string& scenario_file,
                                   const PlanResult& r, const ExportedTrajectory& t,
                                   const std::string& stop_reason) {
    nlohmann::ordered_json j;
    j["scenario"] = scenario.name;
    j["scenario_file"] = scenario_file;
    j["algorithm"] = r.run.algorithm;
    nlohmann::ordered_json parameters = nlohmann::ordered_json::object();
    for (const auto& [name, value] : r.parameters) {
        parameters[name] = value;
    }
    j["parameters"] = parameters;
    j["seed"] = r.run.seed;
    j["threads"] = r.threads;
    j["budget"] = budget_json(r.run.budget);
    j["stop_reason"] = stop_reason.empty() ? std::string(to_string(r.stop_reason)) : stop_reason;
    j["iterations"] = r.iterations;
    j["evaluations"] = r.evaluations;
    j["evaluations_to_first_feasible"] =
        r.evaluations_to_first_feasible >= 0
            ? nlohmann::ordered_json(r.evaluations_to_first_feasible)
            : nlohmann::ordered_json(nullptr);
    j["wall_seconds"] = r.wall_seconds;
    j["evaluation_seconds"] = r.evaluation_seconds;

    // The verdict on the exported rows: the one meaning of "feasible" (docs/cost.md).
    const TrajectoryVerdict& v = t.verdict;
    j["feasible"] = v.feasible;
    j["infeasible_reasons"] = v.reasons;
    nlohmann::ordered_json warnings = nlohmann::ordered_json::array();
    for (const std::string& w : scenario.warnings)
        warnings.push_back(w);
    for (const std::string& w : t.warnings)
        warnings.push_back(w);
    j["warnings"] = warnings;
    nlohmann::ordered_json imposed = nlohmann::ordered_json::array();
    for (const ImposedPoseMatch& m : v.imposed) {
        imposed.push_back({{"name", m.name},
                           {"time_s", m.time},
                           {"position_error_m", m.position_error},
                           {"orientation_error_rad", m.orientation_error}});
    }
    j["verdict"] = {{"feasible", v.feasible},
                    {"rows_outside_position_limits", v.rows_outside_position_limits},
                    {"max_position_limit_excess_rad", v.max_position_limit_excess},
                    {"max_velocity_ratio", v.max_velocity_ratio},
                    {"max_acceleration_ratio", v.max_acceleration_ratio},
                    {"max_step_ratio", v.max_step_ratio},
                    {"path_reachable", v.path_reachable},
                    {"imposed_poses", imposed},
                    {"min_row_clearance_m", number(v.min_row_clearance)},
                    {"min_swept_clearance_m", number(v.min_swept_clearance)},
                    {"clearance_row", v.clearance_row},
                    {"clearance_link", v.clearance_link},
                    {"clearance_obstacle", v.clearance_obstacle},
                    {"colliding_rows", v.colliding_rows},
                    {"bisected_segments", v.bisected_segments},
                    {"uncertified_segments", v.uncertified_segments},
                    {"torque_checked", v.torque_checked},
                    {"max_torque_ratio", v.max_torque_ratio},
                    {"rows_over_torque_limits", v.rows_over_torque_limits},
                    {"static_torque_rows", v.static_torque_rows}};

    // The limits the plan was made and checked with (what the plot tools draw against).
    j["joint_limits"] = joint_limits_json(scenario);

    // The optimisation's view (the scenario's cost at its samples; its own "feasible" is the
    // samples' and ranks candidates, nothing more)...
    j["cost"] = breakdown_to_json(r.cost, scenario.weights);
    j["samples"] = scenario.samples;
    j["execution_time_s"] = number(r.cost.execution_time);
    j["min_clearance_m"] = number(r.cost.min_clearance);
    j["min_manipulability"] = number(r.cost.min_manipulability);
    j["uncertified_segments"] = r.cost.uncertified_segments;

    // ...and the dense re-check of the same path.
    const DenseCheck& d = t.dense;
    j["certified_min_clearance_m"] = number(d.certified_min_clearance);
    j["certified_samples"] = d.samples;
    j["all_dense_samples_reachable"] = d.all_reachable;
    j["collision_free"] =
        v.colliding_rows == 0 && v.uncertified_segments == 0 && !(d.certified_min_clearance <= 0.0);
    j["certification"] = {{"method", "fcl_min_clearance"},
                          {"samples", d.samples},
                          {"clearance_sample", d.clearance_sample},
                          {"clearance_link", d.clearance_link},
                          {"clearance_obstacle", d.clearance_obstacle},
                          {"unreachable_samples", d.unreachable_samples},
                          {"joint_limit_samples", d.joint_limit_samples},
                          {"timing_samples", t.timing_samples},
                          {"timing_failed_samples", t.timing_failed_samples},
                          {"min_manipulability", number(d.min_manipulability)}};

    j["trajectory"] = {{"file", kTrajectoryFile},
                       {"rate_hz", t.rate_hz},
                       {"rows", t.rows.size()},
                       {"dense_duration_s", t.dense_duration},
                       {"time_scale", t.time_scale},
                       {"kinematic_time_scale", t.kinematic_time_scale},
                       {"cost_torque_time_scale", r.cost.torque_time_scale},
                       {"exported_duration_s", t.duration},
                       {"cost_execution_time_s", number(r.cost.execution_time)},
                       {"time_ratio", number(t.time_ratio())},
                       {"scaling_rounds", t.scaling_rounds},
                       {"max_velocity_ratio", t.max_velocity_ratio},
                       {"max_acceleration_ratio", t.max_acceleration_ratio},
                       {"within_joint_limits", t.rows_within_joint_limits}};
    if (scenario.robot.has_torque_limits()) {
        // The dynamics of the rows (trajectory_torques.hpp): peaks against the torque limits.
        const DynamicsModel dynamics(scenario.robot, tip_payload(scenario));
        const TrajectoryTorques torques = trajectory_torques(dynamics, t.rows);
        j["torques"] = {{"file", kTorqueFile},
                        {"payload_kg", tip_payload(scenario).mass},
                        {"enforced", scenario.enforce_torque_limits},
                        {"peak_nm", torques.peak_abs},
                        {"peak_ratio", torques.peak_ratio},
                        {"max_ratio", torques.max_ratio},
                        {"max_ratio_joint", torques.max_ratio_joint + 1},
                        {"max_ratio_time_s", torques.max_ratio_time},
                        {"within_limits", torques.within_limits}};
    }
    j["nurbs"] = nurbs_json(t.curve);
    j["x"] = r.x;
    return j;
}

void write_history_csv(std::ostream& out, const std::vector<IterationRecord>& history) {
    out << "iteration,evaluations,best_cost,mean_cost\n";
    char line[128];
    for (const IterationRecord& h : history) {
        std::snprintf(line, sizeof line, "%llu,%llu,%.17g,%.17g\n",
                      static_cast<unsigned long long>(h.iteration),
                      static_cast<unsigned long long>(h.evaluations), h.best_cost, h.mean_cost);
        out << line;
    }
}

void write_result_files(const std::string& directory, const Scenario& scenario,
                        const std::string& scenario_file, const PlanResult& result,
                        const ExportedTrajectory& trajectory, const std::string& stop_reason) {
    prepare_output_directory(directory);
    const std::filesystem::path dir(directory);
    std::ostringstream csv;
    write_trajectory_csv(csv, trajectory);
    write_file(dir / kTrajectoryFile, csv.str());
    std::ostringstream history;
    write_history_csv(history, result.history);
    write_file(dir / kHistoryFile, history.str());
    if (scenario.robot.has_torque_limits()) {
        const DynamicsModel dynamics(scenario.robot, tip_payload(scenario));
        std::ostringstream torques;
        write_torque_csv(torques, trajectory.rows, trajectory_torques(dynamics, trajectory.rows));
        write_file(dir / kTorqueFile, torques.str());
    }
    write_file(
        dir / kResultFile,
        result_json(scenario, scenario_file, result, trajectory, stop_reason).dump(2) + "\n");
}

}  // namespace trajswarm::cli
