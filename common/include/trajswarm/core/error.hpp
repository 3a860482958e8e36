#pragma once
// The one exception type the core throws at its boundaries (bad input files, bad parameters).
// The message names the problem so that a user can act on it.
#include <stdexcept>
#include <string>

namespace trajswarm {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace trajswarm
