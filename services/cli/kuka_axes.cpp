#include "kuka_axes.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "cli_common.hpp"

namespace trajswarm::cli {
namespace {

constexpr double kDegree = M_PI / 180.0;

}  // namespace

std::string KukaAxisMap::default_path_for(const std::string& urdf_path) {
    const std::filesystem::path urdf(urdf_path);
    return (urdf.parent_path() / (urdf.stem().string() + "_kuka.yaml")).string();
}

KukaAxisMap KukaAxisMap::load(const std::string& path, const RobotModel& model) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw UsageError("KUKA axis mapping: no such file '" + path +
                         "' (give one with --kuka-map FILE; see docs/robot.md)");
    }
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
        throw UsageError("KUKA axis mapping '" + path + "': " + e.what());
    }
    const YAML::Node axes = root["axes"];
    if (!axes || !axes.IsSequence()) {
        throw UsageError("KUKA axis mapping '" + path + "': no 'axes' list");
    }
    if (static_cast<int>(axes.size()) != model.dof()) {
        throw UsageError("KUKA axis mapping '" + path + "': " + std::to_string(axes.size()) +
                         " axes for a robot with " + std::to_string(model.dof()) + " joints");
    }
    KukaAxisMap map;
    map.path_ = path;
    for (std::size_t i = 0; i < axes.size(); ++i) {
        const YAML::Node entry = axes[i];
        const std::string where =
            "KUKA axis mapping '" + path + "', entry " + std::to_string(i + 1) + ": ";
        KukaAxis a;
        try {
            a.axis = entry["axis"].as<std::string>();
            a.joint = entry["joint"].as<std::string>();
            a.sign = entry["sign"].as<double>();
            a.offset_deg = entry["offset_deg"] ? entry["offset_deg"].as<double>() : 0.0;
        } catch (const YAML::Exception&) {
            throw UsageError(where + "needs axis, joint, sign (+1 or -1) and offset_deg (number)");
        }
        if (a.axis != "A" + std::to_string(i + 1)) {
            throw UsageError(where + "axis '" + a.axis + "', expected A" + std::to_string(i + 1));
        }
        if (a.joint != model.joint_names()[i]) {
            throw UsageError(where + "joint '" + a.joint + "', but the robot's joint " +
                             std::to_string(i + 1) + " is '" + model.joint_names()[i] + "'");
        }
        if (a.sign != 1.0 && a.sign != -1.0) {
            throw UsageError(where + "sign must be 1 or -1");
        }
        if (!std::isfinite(a.offset_deg)) {
            throw UsageError(where + "offset_deg must be finite");
        }
        map.axes_.push_back(a);
    }
    return map;
}

std::vector<double> KukaAxisMap::joints_from_axes_deg(const std::vector<double>& axes_deg) const {
    std::vector<double> q(axes_.size());
    for (std::size_t i = 0; i < axes_.size(); ++i) {
        q[i] = (axes_[i].sign * axes_deg.at(i) + axes_[i].offset_deg) * kDegree;
    }
    return q;
}

std::vector<double> KukaAxisMap::axes_deg_from_joints(const std::vector<double>& joints) const {
    std::vector<double> a(axes_.size());
    for (std::size_t i = 0; i < axes_.size(); ++i) {
        a[i] = axes_[i].sign * (joints.at(i) / kDegree - axes_[i].offset_deg);
    }
    return a;
}

std::string KukaAxisMap::describe(const KukaAxis& a) const {
    std::string text = a.joint + " = " + (a.sign < 0 ? "-" : "") + a.axis;
    if (a.offset_deg != 0.0) {
        char offset[48];
        std::snprintf(offset, sizeof offset, " %s %g deg", a.offset_deg < 0 ? "-" : "+",
                      std::fabs(a.offset_deg));
        text += offset;
    }
    return text;
}

}  // namespace trajswarm::cli
