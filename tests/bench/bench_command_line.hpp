#pragma once
// The command line of the optimisation benchmarks (bench_anchors.cpp, bench_pagmo_comparison.cpp):
// "--flag value" pairs, --help, and errors that name the program, show its usage and exit 2.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace trajswarm::bench {

class CommandLine {
  public:
    using Usage = void (*)(const char* program);

    // `tool` prefixes the error messages; `usage` prints the usage text for argv[0].
    CommandLine(const char* tool, Usage usage, int argc, char** argv)
        : tool_(tool), usage_(usage), argc_(argc), argv_(argv) {}

    [[noreturn]] void bad_usage(const std::string& message) const {
        std::fprintf(stderr, "%s: %s\n", tool_, message.c_str());
        usage_(argv_[0]);
        std::exit(2);
    }

    // TEXT as an integer of at least `at_least` (>= 0), or a usage error naming FLAG.
    std::uint64_t count(const std::string& flag, const std::string& text,
                        std::uint64_t at_least = 0) const {
        char* end = nullptr;
        const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || text[0] == '-')
            bad_usage(flag + " needs a non-negative integer, got '" + text + "'");
        if (value < at_least)
            bad_usage(flag + " must be at least " + std::to_string(at_least));
        return value;
    }

    // Calls on_flag(flag, value) for each pair, in order; on_flag returns false for a flag it does
    // not know. --help or -h prints the usage and exits 0.
    template <typename OnFlag>
    void for_each_flag(OnFlag on_flag) const {
        for (int i = 1; i < argc_; ++i) {
            const std::string flag = argv_[i];
            if (flag == "--help" || flag == "-h") {
                usage_(argv_[0]);
                std::exit(0);
            }
            if (i + 1 >= argc_)
                bad_usage("missing value after " + flag);
            const std::string value = argv_[++i];
            if (!on_flag(flag, value))
                bad_usage("unknown option " + flag);
        }
    }

  private:
    const char* tool_;
    Usage usage_;
    int argc_;
    char** argv_;
};

enum class EmptyParts { keep, skip };

// The parts of TEXT between SEPARATORs.
inline std::vector<std::string> split(const std::string& text, char separator, EmptyParts empty) {
    std::vector<std::string> parts;
    std::stringstream stream(text);
    std::string part;
    while (std::getline(stream, part, separator)) {
        if (empty == EmptyParts::keep || !part.empty())
            parts.push_back(part);
    }
    return parts;
}

}  // namespace trajswarm::bench
