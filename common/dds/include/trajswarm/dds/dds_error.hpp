#pragma once
// The exception the DDS layer throws when the middleware cannot be set up as required (missing or
// unsafe profile, failed entity creation, rejected write). The message names the file, topic or
// call that failed.
#include <stdexcept>
#include <string>

namespace trajswarm::dds {

class DdsError : public std::runtime_error {
  public:
    explicit DdsError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace trajswarm::dds
