#pragma once
// Small gtest helpers shared by the unit tests.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "trajswarm/core/error.hpp"

namespace trajswarm::test {

// A number for failure messages, in scientific notation with 4 digits.
inline std::string scientific(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3e", value);
    return text;
}

// Runs f; true if it threw an Error whose message contains `needle`. Adds a failure naming the
// message if it does not, or if nothing was thrown.
template <typename F>
bool throws_error_containing(F f, const std::string& needle) {
    try {
        f();
    } catch (const Error& e) {
        if (std::string(e.what()).find(needle) != std::string::npos)
            return true;
        ADD_FAILURE() << "message '" << e.what() << "' does not mention '" << needle << "'";
        return false;
    }
    ADD_FAILURE() << "no Error thrown (expected one mentioning '" << needle << "')";
    return false;
}

}  // namespace trajswarm::test
