#pragma once
// Checks on untrusted scenario texts before they reach a parser. tinyxml (under urdfdom) and
// yaml-cpp recurse once per nesting level: a URDF nested 100,000 elements deep overflows the stack
// and a deep YAML flow collection does the same. These scans are linear, iterative and allocate
// nothing, so a hostile text is refused in microseconds with a message naming the limit.
#include <cstddef>
#include <string_view>

namespace trajswarm {

struct DocumentLimits {
    std::size_t max_bytes = 1 << 20;        // of one text
    std::size_t max_depth = 64;             // XML element nesting, YAML block/flow nesting
    std::size_t max_elements = 100'000;     // XML elements (a URDF of a 6-axis arm has ~100)
    std::size_t max_yaml_aliases = 64;      // '*alias' uses (alias expansion bombs)
};

// Throws Error("<label>: ...") if `xml` is larger, deeper or has more elements than `limits`
// allow, or its markup is unterminated.
void check_xml_limits(std::string_view xml, const DocumentLimits& limits, std::string_view label);

// Throws Error("<label>: ...") if `yaml` is larger than allowed, nests flow collections or block
// indentation levels deeper than allowed, or uses too many aliases.
void check_yaml_limits(std::string_view yaml, const DocumentLimits& limits,
                       std::string_view label);

}  // namespace trajswarm
