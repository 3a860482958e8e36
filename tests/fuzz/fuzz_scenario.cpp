// The scenario loader as the coordinator and the workers run it on a received request: the
// document limits (check_yaml_limits), then build_scenario on the YAML text with the shipped
// KR15 URDF (so that a valid document gets past the robot to the poses, path and obstacles).
// Any outcome but a Scenario or an Error is a finding.
#include <fstream>
#include <iterator>
#include <string>

#include <console_bridge/console.h>

#include "fuzz_target.hpp"
#include "trajswarm/core/document_limits.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace {
const std::string& kr15_urdf() {
    static const std::string text = [] {
        console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
        std::ifstream in(std::string(TRAJSWARM_DEPLOY_DIR) + "/robots/kr15/kr15.urdf");
        return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }();
    return text;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    trajswarm::ScenarioSources sources;
    sources.label = "fuzz";
    sources.yaml.assign(reinterpret_cast<const char*>(data), size);
    sources.urdf_xml = kr15_urdf();
    try {
        trajswarm::check_yaml_limits(sources.yaml, trajswarm::DocumentLimits{}, "scenario YAML");
        const trajswarm::Scenario scenario = trajswarm::build_scenario(sources);
        (void)scenario.samples;
    } catch (const trajswarm::Error&) {
    }
    return 0;
}
