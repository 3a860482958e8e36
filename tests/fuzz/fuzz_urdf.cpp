// The URDF loader as the coordinator and the workers run it on a received text: the document
// limits first (check_xml_limits), then RobotModel::from_urdf_string (urdfdom, tinyxml). Any
// outcome but a model or an Error is a finding.
#include <string>

#include <console_bridge/console.h>

#include "fuzz_target.hpp"
#include "trajswarm/core/document_limits.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/robot/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = [] {
        console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
        return true;
    }();
    (void)quiet;
    const std::string urdf(reinterpret_cast<const char*>(data), size);
    try {
        trajswarm::check_xml_limits(urdf, trajswarm::DocumentLimits{}, "robot URDF");
        const trajswarm::RobotModel model = trajswarm::RobotModel::from_urdf_string(urdf);
        (void)model.dof();
    } catch (const trajswarm::Error&) {
    }
    return 0;
}
