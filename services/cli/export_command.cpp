#include "export_command.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "kuka_axes.hpp"
#include "result_files.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

namespace trajswarm::cli {
namespace {

namespace fs = std::filesystem;

struct ExportOptions {
    std::string result_dir;
    std::string format;
    std::string out_dir;   // empty: the result directory
    std::string name;      // empty: from the scenario's name
    std::string scenario;  // empty: result.json's scenario_file
    std::string urdf;      // overrides the scenario's robot
    std::string kuka_map;  // empty: beside --urdf, or the shipped KR15's
    double krl_interval = 0.05;
    bool force = false;
};

// One row of trajectory.csv: t, q1..q6, qd1..qd6, qdd1..qdd6 (the pose columns are not needed).
struct Row {
    double t = 0.0;
    std::vector<double> q, qd, qdd;
};

struct Trajectory {
    std::vector<Row> rows;
    std::string text;  // the file as read, for --format csv
};

std::string read_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw UsageError("cannot read '" + path.string() + "'");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

Trajectory read_trajectory(const fs::path& path, int dof) {
    Trajectory t;
    t.text = read_text(path);
    std::istringstream in(t.text);
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> columns = trajectory_csv_columns();
    std::string expected;
    for (std::size_t i = 0; i < columns.size(); ++i)
        expected += (i ? "," : "") + columns[i];
    if (line != expected)
        throw UsageError("'" + path.string() + "': unexpected header (expected '" + expected +
                         "')");
    int number = 1;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty())
            continue;
        const std::vector<double> v = parse_number_list(
            line, columns.size(), "'" + path.string() + "' line " + std::to_string(number));
        Row row;
        row.t = v[0];
        row.q.assign(v.begin() + 1, v.begin() + 1 + dof);
        row.qd.assign(v.begin() + 7, v.begin() + 7 + dof);
        row.qdd.assign(v.begin() + 13, v.begin() + 13 + dof);
        if (!t.rows.empty() && !(row.t > t.rows.back().t))
            throw UsageError("'" + path.string() + "' line " + std::to_string(number) +
                             ": time does not increase");
        t.rows.push_back(std::move(row));
    }
    if (t.rows.size() < 2)
        throw UsageError("'" + path.string() + "': fewer than two rows");
    return t;
}

// A scenario path as result.json records it (relative to where `plan` ran): tried as given,
// against the result folder, then the repository the build comes from.
std::optional<std::string> find_scenario(const std::string& recorded, const fs::path& result_dir) {
    std::error_code ec;
    for (const fs::path& candidate : {fs::path(recorded), result_dir / recorded,
                                      fs::path(TRAJSWARM_DEPLOY_DIR).parent_path() / recorded}) {
        if (!recorded.empty() && fs::is_regular_file(candidate, ec))
            return candidate.string();
    }
    return std::nullopt;
}

std::string shipped_kuka_map() {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/robots/kr15/kr15_kuka.yaml";
}

// KRL names: at most 24 characters, letters, digits and '_', not starting with a digit.
std::string krl_name(const std::string& wanted) {
    std::string name;
    for (char c : wanted)
        name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0])))
        name = "ts_" + name;
    return name.substr(0, 24);
}

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out)
        throw UsageError("cannot write '" + path.string() + "'");
    std::cout << path.string() << "\n";
}

std::string format_number(const char* format, double v) {
    if (v == 0.0)
        v = 0.0;  // no "-0"
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, format, v);
    return buffer;
}

// The rows the KRL spline passes through: the first, then the first row at or after each
// multiple of `interval`, and the last.
std::vector<std::size_t> krl_rows(const Trajectory& t, double interval) {
    std::vector<std::size_t> picked{0};
    double next = t.rows.front().t + interval;
    for (std::size_t i = 1; i + 1 < t.rows.size(); ++i) {
        if (t.rows[i].t >= next - 1e-12) {
            picked.push_back(i);
            while (next <= t.rows[i].t + 1e-12)
                next += interval;
        }
    }
    picked.push_back(t.rows.size() - 1);
    return picked;
}

void export_krl(const ExportOptions& o, const Trajectory& t, const KukaAxisMap& map,
                const nlohmann::json& result, const fs::path& out, const std::string& name) {
    const std::vector<std::size_t> rows = krl_rows(t, o.krl_interval);
    const double duration = t.rows.back().t - t.rows.front().t;
    const std::string about = "; trajswarm export: scenario '" +
                              result.value("scenario", std::string("?")) + "', algorithm " +
                              result.value("algorithm", std::string("?")) + ", seed " +
                              std::to_string(result.value("seed", 0LL)) + ", feasible " +
                              (result.value("feasible", false) ? "true" : "false") + "\n";

    std::ostringstream dat;
    dat << "&ACCESS RVP\n&REL 1\nDEFDAT " << name << "\n"
        << about << "; Axis positions A1-A6 in degrees (KUKA convention, mapping " << map.path()
        << ").\n";
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const Row& row = t.rows[rows[k]];
        const std::vector<double> a = map.axes_deg_from_joints(row.q);
        dat << "; XP" << k + 1 << ": trajectory.csv row " << rows[k] + 1
            << ", t = " << format_number("%.6f", row.t) << " s\n";
        dat << "DECL E6AXIS XP" << k + 1 << "={";
        for (std::size_t j = 0; j < a.size(); ++j)
            dat << (j ? "," : "") << "A" << j + 1 << " " << format_number("%.9f", a[j]);
        dat << ",E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}\n";
    }
    dat << "ENDDAT\n";

    std::ostringstream src;
    src << "&ACCESS RVP\n&REL 1\nDEF " << name << "( )\n"
        << about << "; " << rows.size() << " points of " << t.rows.size()
        << " rows of trajectory.csv, one every " << o.krl_interval << " s, "
        << format_number("%.6f", duration) << " s in all.\n"
        << "; The TIME_BLOCK gives each spline segment its share of the planned time; the\n"
        << "; controller keeps the points and the segment times, not the planned velocity\n"
        << "; profile between the points (docs/export.md). Run at 100 % program override.\n"
        << "  BAS(#INITMOV, 0)\n"
        << "  ; move to the start slowly (10 % axis speed)\n";
    for (int j = 1; j <= 6; ++j)
        src << "  $VEL_AXIS[" << j << "] = 10\n";
    src << "  PTP XP1\n  ; the planned motion: full axis speed and acceleration, the TIME_BLOCK "
           "sets the timing\n";
    for (int j = 1; j <= 6; ++j)
        src << "  $VEL_AXIS[" << j << "] = 100\n  $ACC_AXIS[" << j << "] = 100\n";
    src << "  PTP_SPLINE\n    TIME_BLOCK START\n";
    for (std::size_t k = 1; k < rows.size(); ++k) {
        const double segment = t.rows[rows[k]].t - t.rows[rows[k - 1]].t;
        src << "    SPTP XP" << k + 1
            << "\n    TIME_BLOCK PART = " << format_number("%.6f", 100.0 * segment / duration)
            << "\n";
    }
    src << "    TIME_BLOCK END = " << format_number("%.6f", duration) << "\n  ENDSPLINE\nEND\n";
    write_text(out / (name + ".src"), src.str());
    write_text(out / (name + ".dat"), dat.str());
}

std::string yaml_list(const std::vector<double>& values) {
    std::string text = "[";
    for (std::size_t i = 0; i < values.size(); ++i)
        text += (i ? ", " : "") + format_number("%.17g", values[i]);
    return text + "]";
}

void export_ros(const Trajectory& t, const RobotModel& robot, const fs::path& out,
                const std::string& name) {
    std::ostringstream y;
    y << "# trajectory_msgs/JointTrajectory written by trajswarm export (docs/export.md):\n"
         "# positions rad, velocities rad/s, accelerations rad/s^2, URDF joint convention.\n"
      << "header:\n  seq: 0\n  stamp: {secs: 0, nsecs: 0}\n  frame_id: \"" << robot.base_link()
      << "\"\njoint_names: [";
    for (int j = 0; j < robot.dof(); ++j)
        y << (j ? ", " : "") << "\"" << robot.joint_names()[j] << "\"";
    y << "]\npoints:\n";
    for (const Row& row : t.rows) {
        const double since = row.t - t.rows.front().t;
        long long secs = static_cast<long long>(std::floor(since));
        long long nsecs = std::llround((since - static_cast<double>(secs)) * 1e9);
        if (nsecs >= 1000000000LL) {
            ++secs;
            nsecs -= 1000000000LL;
        }
        y << "  - positions: " << yaml_list(row.q) << "\n    velocities: " << yaml_list(row.qd)
          << "\n    accelerations: " << yaml_list(row.qdd)
          << "\n    effort: []\n    time_from_start: {secs: " << secs << ", nsecs: " << nsecs
          << "}\n";
    }
    write_text(out / (name + "_joint_trajectory.yaml"), y.str());
}

int run_export(const ExportOptions& o) {
    const fs::path dir(o.result_dir);
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw UsageError("--result: '" + o.result_dir + "' is not a directory");
    for (const char* file : {kResultFile, kTrajectoryFile}) {
        if (!fs::is_regular_file(dir / file, ec))
            throw UsageError("--result: '" + o.result_dir + "' is not a result directory (no " +
                             file + ")");
    }
    if (!(o.krl_interval > 0) || !std::isfinite(o.krl_interval))
        throw UsageError("--krl-interval: must be a positive number of seconds");
    nlohmann::json result;
    try {
        result = nlohmann::json::parse(read_text(dir / kResultFile));
    } catch (const nlohmann::json::exception& e) {
        throw UsageError("'" + (dir / kResultFile).string() + "': not valid JSON: " + e.what());
    }
    if (!result.contains("feasible") || !result["feasible"].is_boolean())
        throw UsageError("'" + (dir / kResultFile).string() + "' has no boolean \"feasible\"");
    if (!result["feasible"].get<bool>()) {
        if (!o.force)
            throw UsageError("export: the result in '" + o.result_dir +
                             "' is infeasible (result.json: \"feasible\": false); a robot should "
                             "not run it. --force exports it anyway");
        spdlog::warn("export: exporting an infeasible result (--force)");
    }

    // The robot: joint names for ROS, joint order for the KUKA mapping.
    std::optional<RobotModel> robot;
    std::string kuka_map = o.kuka_map;
    if (!o.urdf.empty()) {
        robot = RobotModel::from_urdf_file(o.urdf, "base_link", "tool0");
        if (kuka_map.empty())
            kuka_map = KukaAxisMap::default_path_for(o.urdf);
    } else {
        const std::string recorded =
            o.scenario.empty() ? result.value("scenario_file", std::string()) : o.scenario;
        const std::optional<std::string> scenario = find_scenario(recorded, dir);
        if (!scenario)
            throw UsageError("export: cannot find the scenario '" + recorded +
                             "' (give --scenario FILE, or --urdf FILE for the robot)");
        robot = load_scenario(*scenario, robot_search_path()).robot;
        if (kuka_map.empty() && o.format == "krl") {
            if (robot->name() != "kuka_kr15")
                throw UsageError("export: robot '" + robot->name() +
                                 "' has no known KUKA axis mapping: give --kuka-map FILE");
            kuka_map = shipped_kuka_map();
        }
    }
    const Trajectory trajectory = read_trajectory(dir / kTrajectoryFile, robot->dof());

    const fs::path out = o.out_dir.empty() ? dir : fs::path(o.out_dir);
    if (!o.out_dir.empty())
        prepare_output_directory(o.out_dir);
    const std::string name = krl_name(
        o.name.empty() ? "ts_" + result.value("scenario", std::string("trajectory")) : o.name);
    if (!o.name.empty() && name != o.name)
        throw UsageError("--name: '" + o.name +
                         "' is not a KRL name (at most 24 letters, digits or '_', not starting "
                         "with a digit); '" +
                         name + "' would be");
    if (o.format == "krl") {
        export_krl(o, trajectory, KukaAxisMap::load(kuka_map, *robot), result, out, name);
    } else if (o.format == "ros") {
        export_ros(trajectory, *robot, out, name);
    } else {
        write_text(out / (name + ".csv"), trajectory.text);
    }
    return 0;
}

}  // namespace

void add_export_command(CLI::App& app, std::function<int()>& action) {
    auto o = std::make_shared<ExportOptions>();
    CLI::App* sub = app.add_subcommand(
        "export",
        "write a result's trajectory as a KUKA KRL program, a ROS JointTrajectory or CSV");
    sub->add_option("--result", o->result_dir, "result directory written by `trajswarm plan --out`")
        ->required();
    sub->add_option("--format", o->format, "krl, ros or csv")
        ->required()
        ->check(CLI::IsMember({"krl", "ros", "csv"}));
    sub->add_option("--out", o->out_dir, "folder for the files (default: the result directory)");
    sub->add_option("--name", o->name,
                    "program / file name (default: ts_<scenario name>, cut to 24 characters)");
    sub->add_option("--scenario", o->scenario,
                    "scenario YAML, for the robot (default: result.json's scenario_file)");
    sub->add_option("--urdf", o->urdf, "robot description instead of the scenario's");
    sub->add_option("--kuka-map", o->kuka_map,
                    "URDF joints <-> A1-A6 mapping for krl (default: beside --urdf, or the "
                    "shipped KR15's)");
    sub->add_option("--krl-interval", o->krl_interval,
                    "krl: seconds between the spline's points (rows of trajectory.csv)")
        ->capture_default_str();
    sub->add_flag("--force", o->force, "export even if result.json says the result is infeasible");
    sub->callback([o, &action] { action = [o] { return run_export(*o); }; });
}

}  // namespace trajswarm::cli
