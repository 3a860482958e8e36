#include "trajswarm/dds/settings.hpp"

#include <cstdlib>

#ifndef TRAJSWARM_DEPLOY_DIR
#error "TRAJSWARM_DEPLOY_DIR must be defined by the build (path of the deploy/ folder)"
#endif

namespace trajswarm::dds {

std::string default_profile_path() {
    const char* from_environment = std::getenv("TRAJSWARM_DDS_PROFILE");
    if (from_environment != nullptr && *from_environment != '\0')
        return from_environment;
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/dds/loopback.xml";
}

}  // namespace trajswarm::dds
