#pragma once
// The mapping between a robot model's URDF joints and KUKA's axes A1-A6 (docs/robot.md, "KUKA axes
// A1-A6"): q_i = sign_i * A_i + offset_i, read from a YAML file such as
// deploy/robots/kr15/kr15_kuka.yaml.
#include <string>
#include <vector>

#include "trajswarm/robot/robot_model.hpp"

namespace trajswarm::cli {

struct KukaAxis {
    std::string axis;   // "A1".."A6"
    std::string joint;  // the URDF joint it drives
    double sign = 1.0;  // +1 or -1
    double offset_deg = 0.0;
};

class KukaAxisMap {
  public:
    // Reads and checks the file against `model`: one entry per joint, in the model's joint order,
    // axes A1..An in order, signs +-1, finite offsets. Throws UsageError naming the file and entry.
    static KukaAxisMap load(const std::string& path, const RobotModel& model);

    // The mapping file that belongs to a URDF: "<folder>/<stem>_kuka.yaml" (kr15.urdf ->
    // kr15_kuka.yaml).
    static std::string default_path_for(const std::string& urdf_path);

    const std::vector<KukaAxis>& axes() const { return axes_; }
    const std::string& path() const { return path_; }

    std::vector<double> joints_from_axes_deg(const std::vector<double>& axes_deg) const;
    std::vector<double> axes_deg_from_joints(const std::vector<double>& joints) const;

    // "joint_1 = -A1", "joint_3 = A3 - 90 deg"
    std::string describe(const KukaAxis& a) const;

  private:
    std::string path_;
    std::vector<KukaAxis> axes_;
};

}  // namespace trajswarm::cli
