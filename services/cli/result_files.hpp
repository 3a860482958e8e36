#pragma once
// The three files of a planning run: trajectory.csv (timed samples), result.json (what was run
// and what came out), history.csv (convergence). Built only from the scenario, a PlanResult
// (plain data, however it was obtained: in process or from a distributed run) and the
// ExportedTrajectory computed from its best decision vector.
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "trajswarm/optim/optimizer.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

namespace trajswarm::cli {

// File names inside the output directory.
inline const char* const kTrajectoryFile = "trajectory.csv";
inline const char* const kResultFile = "result.json";
inline const char* const kHistoryFile = "history.csv";
// Joint torques of the rows (t, tau1..tau6), when the robot has torque limits.
inline const char* const kTorqueFile = "torques.csv";

// Creates `directory` (and parents) if needed and checks that files can be created in it, so a
// run fails before it starts rather than after. Throws UsageError naming the directory.
void prepare_output_directory(const std::string& directory);

// result.json's content. `scenario_file` is reported as given (may be empty). Non-finite numbers
// are written as null.
// `stop_reason` replaces to_string(result.stop_reason) when not empty (a run stopped from outside:
// "interrupted", "timeout", ...).
nlohmann::ordered_json result_json(const Scenario& scenario, const std::string& scenario_file,
                                   const PlanResult& result, const ExportedTrajectory& trajectory,
                                   const std::string& stop_reason = "");

// "iteration,evaluations,best_cost,mean_cost", one line per completed iteration; 17 significant
// digits, "inf" where no finite cost exists.
void write_history_csv(std::ostream& out, const std::vector<IterationRecord>& history);

// Writes the three files into `directory` (prepared first). Throws UsageError if a file cannot
// be written.
void write_result_files(const std::string& directory, const Scenario& scenario,
                        const std::string& scenario_file, const PlanResult& result,
                        const ExportedTrajectory& trajectory, const std::string& stop_reason = "");

}  // namespace trajswarm::cli
