#pragma once
// Shared helpers for unit tests: paths to shipped files, the DH reference model of the KR15.
#include <array>
#include <cmath>
#include <random>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "trajswarm/spatial/pose.hpp"
#include "trajswarm/robot/robot_model.hpp"

namespace trajswarm::test {

inline std::string deploy_path(const std::string& relative) {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/" + relative;
}

inline RobotModel load_kr15() {
    RobotModel model = RobotModel::from_urdf_file(deploy_path("robots/kr15/kr15.urdf"));
    model.load_acceleration_limits(deploy_path("robots/kr15/kr15_limits.yaml"));
    return model;
}

// Standard DH table of shared/notes/kr15.md, written independently of the URDF.
inline Transform kr15_dh_flange(const double* q) {
    static const double d[6] = {0.675, 0, 0, 0.60, 0, -0.14};
    static const double a[6] = {0.30, 0.65, 0.15, 0, 0, 0};
    static const double alpha[6] = {-M_PI / 2, 0, -M_PI / 2, M_PI / 2, M_PI / 2, M_PI};
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 6; ++i) {
        const double ct = std::cos(q[i]), st = std::sin(q[i]);
        const double ca = std::cos(alpha[i]), sa = std::sin(alpha[i]);
        Eigen::Matrix4d ti;
        ti << ct, -st * ca, st * sa, a[i] * ct,  //
            st, ct * ca, -ct * sa, a[i] * st,    //
            0, sa, ca, d[i],                     //
            0, 0, 0, 1;
        t = t * ti;
    }
    Transform out;
    out.rotation = t.block<3, 3>(0, 0);
    out.translation = t.block<3, 1>(0, 3);
    return out;
}

inline std::array<double, 6> random_in_limits(const RobotModel& model, std::mt19937_64& rng) {
    std::array<double, 6> q{};
    for (int j = 0; j < 6; ++j) {
        std::uniform_real_distribution<double> u(model.limits()[j].lower, model.limits()[j].upper);
        q[j] = u(rng);
    }
    return q;
}

}  // namespace trajswarm::test
