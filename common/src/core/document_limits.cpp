#include "trajswarm/core/document_limits.hpp"

#include <string>
#include <vector>

#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

[[noreturn]] void refuse(std::string_view label, const std::string& what) {
    throw Error(std::string(label) + ": " + what);
}

void check_size(std::string_view text, const DocumentLimits& limits, std::string_view label) {
    if (text.size() > limits.max_bytes) {
        refuse(label, std::to_string(text.size()) + " bytes, at most " +
                          std::to_string(limits.max_bytes) + " are accepted");
    }
}

// Index just past `terminator` at or after `from`, or refuses an unterminated construct.
std::size_t skip_past(std::string_view text, std::size_t from, std::string_view terminator,
                      std::string_view label, const char* what) {
    const std::size_t end = text.find(terminator, from);
    if (end == std::string_view::npos) {
        refuse(label, std::string("unterminated ") + what);
    }
    return end + terminator.size();
}

}  // namespace

void check_xml_limits(std::string_view xml, const DocumentLimits& limits,
                      std::string_view label) {
    check_size(xml, limits, label);
    std::size_t depth = 0;
    std::size_t elements = 0;
    std::size_t i = 0;
    while ((i = xml.find('<', i)) != std::string_view::npos) {
        const std::string_view rest = xml.substr(i);
        if (rest.substr(0, 4) == "<!--") {
            i = skip_past(xml, i + 4, "-->", label, "comment");
        } else if (rest.substr(0, 9) == "<![CDATA[") {
            i = skip_past(xml, i + 9, "]]>", label, "CDATA section");
        } else if (rest.substr(0, 2) == "<?" || rest.substr(0, 2) == "<!") {
            i = skip_past(xml, i + 2, ">", label, "declaration");
        } else if (rest.substr(0, 2) == "</") {
            i = skip_past(xml, i + 2, ">", label, "closing tag");
            if (depth > 0)
                --depth;
        } else {
            // An opening tag: find its end outside quoted attribute values.
            std::size_t j = i + 1;
            char quote = 0;
            for (; j < xml.size(); ++j) {
                const char c = xml[j];
                if (quote != 0) {
                    if (c == quote)
                        quote = 0;
                } else if (c == '"' || c == '\'') {
                    quote = c;
                } else if (c == '>') {
                    break;
                }
            }
            if (j >= xml.size()) {
                refuse(label, "unterminated element tag");
            }
            ++elements;
            if (elements > limits.max_elements) {
                refuse(label, "more than " + std::to_string(limits.max_elements) +
                                  " XML elements");
            }
            if (xml[j - 1] != '/') {
                ++depth;
                if (depth > limits.max_depth) {
                    refuse(label, "XML elements nested more than " +
                                      std::to_string(limits.max_depth) + " deep");
                }
            }
            i = j + 1;
        }
    }
}

void check_yaml_limits(std::string_view yaml, const DocumentLimits& limits,
                       std::string_view label) {
    check_size(yaml, limits, label);
    std::size_t flow_depth = 0;
    std::size_t aliases = 0;
    std::vector<std::size_t> indents;  // block indentation levels open on the current line
    bool at_line_start = true;
    std::size_t column = 0;
    char quote = 0;
    for (std::size_t i = 0; i < yaml.size(); ++i) {
        const char c = yaml[i];
        if (c == '\n') {
            at_line_start = true;
            column = 0;
            if (quote == '\'')
                quote = 0;  // a single-quoted scalar may span lines, but rarely: be lenient
            continue;
        }
        if (at_line_start) {
            if (c == ' ' || c == '-' || c == '\t') {
                ++column;  // "- " sequence entries nest like indentation
                continue;
            }
            at_line_start = false;
            if (c != '#' && flow_depth == 0 && quote == 0) {
                while (!indents.empty() && indents.back() >= column)
                    indents.pop_back();
                indents.push_back(column);
                if (indents.size() > limits.max_depth) {
                    refuse(label, "YAML blocks nested more than " +
                                      std::to_string(limits.max_depth) + " deep");
                }
            }
        }
        if (quote != 0) {
            if (c == '\\' && quote == '"') {
                ++i;
            } else if (c == quote) {
                quote = 0;
            }
            continue;
        }
        switch (c) {
            case '"':
            case '\'':
                quote = c;
                break;
            case '#':
                while (i + 1 < yaml.size() && yaml[i + 1] != '\n')
                    ++i;
                break;
            case '[':
            case '{':
                if (++flow_depth > limits.max_depth) {
                    refuse(label, "YAML flow collections nested more than " +
                                      std::to_string(limits.max_depth) + " deep");
                }
                break;
            case ']':
            case '}':
                if (flow_depth > 0)
                    --flow_depth;
                break;
            case '*':
                if (++aliases > limits.max_yaml_aliases) {
                    refuse(label, "more than " + std::to_string(limits.max_yaml_aliases) +
                                      " YAML aliases");
                }
                break;
            default:
                break;
        }
    }
}

}  // namespace trajswarm
