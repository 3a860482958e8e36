#pragma once
// An engine's parameters as a struct with real types (counts, enums, flags, reals), listed once:
// the struct's member initialisers are the defaults and its visit() names every member with its
// range and description, in the documented order. From that one list come the specs the registry
// publishes, the parsing of a name=value map (AlgorithmParameters, what the CLI and the wire
// carry) and the resolved name=value list an engine reports and snapshots.
//
// A parameter struct P provides
//   static constexpr const char* kAlgorithm;  // the registry name of its engine
//   template <typename Self, typename Visitor> static void visit(Self& p, Visitor&& field);
// with visit calling field(member, "name", min, max, "description") for every member, where the
// member is a double, an unsigned count, a bool (0/1) or an enum (its integer values). An engine
// derives from TypedEngine<P> (below).
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

// Checks overrides against specs: unknown names, non-finite or out-of-range values and
// non-integers for integer parameters throw Error naming the algorithm and the parameter.
void check_parameter_overrides(const std::string& algorithm,
                               const std::vector<ParameterSpec>& specs,
                               const AlgorithmParameters& overrides);

namespace typed_parameters_detail {

template <typename T>
double to_double(const T& value) {
    if constexpr (std::is_enum_v<T>) {
        return static_cast<double>(static_cast<std::underlying_type_t<T>>(value));
    } else if constexpr (std::is_same_v<T, bool>) {
        return value ? 1.0 : 0.0;
    } else {
        return static_cast<double>(value);
    }
}

// value has passed check_parameter_overrides: finite, in range, integral where T is.
template <typename T>
void assign(double value, T& field) {
    if constexpr (std::is_enum_v<T>) {
        field = static_cast<T>(static_cast<std::underlying_type_t<T>>(value));
    } else if constexpr (std::is_same_v<T, bool>) {
        field = value != 0.0;
    } else {
        field = static_cast<T>(value);
    }
}

template <typename T>
constexpr bool is_integer = !std::is_floating_point_v<T>;

}  // namespace typed_parameters_detail

// An enumerator's integer value, as the upper bound of an enum parameter's range: the range
// is then tied to the enum, field(p.topology, "topology", 0, enum_number(PsoTopology::ring), ...).
template <typename E>
constexpr double enum_number(E value) {
    static_assert(std::is_enum_v<E>, "enum_number takes an enumerator");
    return static_cast<double>(static_cast<std::underlying_type_t<E>>(value));
}

// Names, defaults, ranges and descriptions of P's members, in visit() order.
template <typename P>
const std::vector<ParameterSpec>& typed_parameter_specs() {
    static const std::vector<ParameterSpec> specs = [] {
        std::vector<ParameterSpec> out;
        const P defaults{};
        P::visit(defaults, [&out](const auto& member, const char* name, double min_value,
                                  double max_value, const char* description) {
            using T = std::decay_t<decltype(member)>;
            out.push_back({name, typed_parameters_detail::to_double(member), min_value, max_value,
                           typed_parameters_detail::is_integer<T>, description});
        });
        return out;
    }();
    return specs;
}

// P's defaults with the overrides applied; Error (check_parameter_overrides) for a bad override.
template <typename P>
P parse_typed_parameters(const std::string& algorithm, const AlgorithmParameters& overrides) {
    check_parameter_overrides(algorithm, typed_parameter_specs<P>(), overrides);
    P parameters{};
    P::visit(parameters, [&overrides](auto& member, const char* name, double, double, const char*) {
        const auto found = overrides.find(name);
        if (found != overrides.end()) {
            typed_parameters_detail::assign(found->second, member);
        }
    });
    return parameters;
}

// The name=value list of P's members in visit() order (Optimizer::parameters()).
template <typename P>
std::vector<std::pair<std::string, double>> typed_parameter_list(const P& parameters) {
    std::vector<std::pair<std::string, double>> list;
    P::visit(parameters,
             [&list](const auto& member, const char* name, double, double, const char*) {
                 list.emplace_back(name, typed_parameters_detail::to_double(member));
             });
    return list;
}

// The base of an engine with typed parameters P: its specs and the parsing of a name=value map
// (what the registry's factory calls), and the parameters themselves as params_.
template <typename P>
class TypedEngine : public Optimizer {
  public:
    using Parameters = P;

    static const std::vector<ParameterSpec>& parameter_specs() {
        return typed_parameter_specs<P>();
    }
    // The defaults with `overrides` applied; Error naming a bad name or value.
    static P parse_parameters(const AlgorithmParameters& overrides) {
        return parse_typed_parameters<P>(P::kAlgorithm, overrides);
    }

  protected:
    TypedEngine(const Bounds& bounds, std::uint64_t seed, const P& parameters)
        : Optimizer(P::kAlgorithm, bounds, seed, typed_parameter_list(parameters)),
          params_(parameters) {}

    const P params_;
};

}  // namespace trajswarm
