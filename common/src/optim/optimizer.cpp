#include "trajswarm/optim/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/algorithms/typed_parameters.hpp"

namespace trajswarm {
namespace {

constexpr std::uint64_t kSnapshotMagic = 0x3154504f57535254ULL;  // "TRSWOPT1"
constexpr std::uint64_t kSnapshotVersion = 1;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string format_number(double value) {
    std::ostringstream out;
    out.precision(17);
    out << value;
    return out.str();
}

std::string known_parameter_names(const std::vector<ParameterSpec>& specs) {
    std::string names;
    for (const ParameterSpec& spec : specs) {
        names += names.empty() ? "" : ", ";
        names += spec.name;
    }
    return names;
}

}  // namespace

void check_parameter_overrides(const std::string& algorithm,
                               const std::vector<ParameterSpec>& specs,
                               const AlgorithmParameters& overrides) {
    for (const auto& [name, value] : overrides) {
        // An init-capture: C++17 cannot capture a structured binding (clang refuses it).
        const auto spec =
            std::find_if(specs.begin(), specs.end(),
                         [&wanted = name](const ParameterSpec& s) { return wanted == s.name; });
        if (spec == specs.end()) {
            throw Error("unknown parameter '" + name + "' for algorithm '" + algorithm +
                        "' (known: " + known_parameter_names(specs) + ")");
        }
        const std::string what = "parameter '" + name + "' of algorithm '" + algorithm + "'";
        if (!std::isfinite(value)) {
            throw Error(what + " must be finite, got " + format_number(value));
        }
        if (value < spec->min_value || value > spec->max_value) {
            throw Error(what + " must be in [" + format_number(spec->min_value) + ", " +
                        format_number(spec->max_value) + "], got " + format_number(value));
        }
        if (spec->integer && value != std::floor(value)) {
            throw Error(what + " must be an integer, got " + format_number(value));
        }
    }
}

namespace {

std::vector<std::pair<std::string, double>> resolve_parameters(
    const std::string& algorithm, const std::vector<ParameterSpec>& specs,
    const AlgorithmParameters& overrides) {
    check_parameter_overrides(algorithm, specs, overrides);
    std::vector<std::pair<std::string, double>> resolved;
    resolved.reserve(specs.size());
    for (const ParameterSpec& spec : specs) {
        const auto found = overrides.find(spec.name);
        resolved.emplace_back(spec.name,
                              found == overrides.end() ? spec.default_value : found->second);
    }
    return resolved;
}

// The snapshot's header: what restore() needs to make the engine before it reads the state.
void header_fields(SnapshotArchive& archive, std::string& algorithm, Bounds& bounds,
                   std::uint64_t& seed, std::vector<std::pair<std::string, double>>& parameters) {
    std::uint64_t magic = kSnapshotMagic;
    archive.field(magic);
    if (magic != kSnapshotMagic) {
        throw Error("restore: not a trajswarm optimizer snapshot");
    }
    std::uint64_t version = kSnapshotVersion;
    archive.field(version);
    if (version != kSnapshotVersion) {
        throw Error("restore: unsupported snapshot version " + std::to_string(version));
    }
    archive.field(algorithm);
    archive.field(bounds.lower);
    archive.field(bounds.upper);
    archive.field(seed);
    archive.sequence(parameters, 16, [&archive](std::pair<std::string, double>& parameter) {
        archive.field(parameter.first);
        archive.field(parameter.second);
    });
}

}  // namespace

void validate_bounds(const Bounds& bounds) {
    if (bounds.lower.empty()) {
        throw Error("bounds: dimension must be at least 1 (lower is empty)");
    }
    if (bounds.lower.size() != bounds.upper.size()) {
        throw Error("bounds: lower has " + std::to_string(bounds.lower.size()) +
                    " entries but upper has " + std::to_string(bounds.upper.size()));
    }
    for (std::size_t i = 0; i < bounds.lower.size(); ++i) {
        const double low = bounds.lower[i];
        const double high = bounds.upper[i];
        const std::string index = "[" + std::to_string(i) + "]";
        if (!std::isfinite(low)) {
            throw Error("bounds: lower" + index + " is not finite (" + format_number(low) + ")");
        }
        if (!std::isfinite(high)) {
            throw Error("bounds: upper" + index + " is not finite (" + format_number(high) + ")");
        }
        if (low > high) {
            throw Error("bounds: lower" + index + " = " + format_number(low) + " exceeds upper" +
                        index + " = " + format_number(high));
        }
        if (!std::isfinite(high - low)) {
            throw Error("bounds: the range of index " + std::to_string(i) + " overflows a double");
        }
    }
}

double reflect_excursion_into_bounds(double value, double low, double high) {
    if (std::isnan(value)) {
        return low;
    }
    if (value >= low && value <= high) {
        return value;
    }
    if (!(high > low)) {
        return low;
    }
    const double excursion = value - low;
    if (!std::isfinite(excursion)) {
        return value > high ? high : low;
    }
    const double range = high - low;
    const double period = 2.0 * range;
    double offset = std::fmod(excursion, period);  // exact
    if (offset < 0.0) {
        offset += period;
    }
    const double mirrored = offset <= range ? offset : period - offset;
    return std::min(std::max(low + mirrored, low), high);
}

double mean_of_finite(const std::vector<double>& values) {
    double sum = 0.0;
    std::size_t count = 0;
    for (double value : values) {
        if (std::isfinite(value)) {
            sum += value;
            ++count;
        }
    }
    return count == 0 ? kInfinity : sum / static_cast<double>(count);
}

Optimizer::Optimizer(std::string algorithm, Bounds bounds, std::uint64_t seed,
                     const std::vector<ParameterSpec>& specs, const AlgorithmParameters& overrides)
    : algorithm_(std::move(algorithm)), bounds_(std::move(bounds)), seed_(seed), random_(seed) {
    validate_bounds(bounds_);
    parameters_ = resolve_parameters(algorithm_, specs, overrides);
}

Optimizer::Optimizer(std::string algorithm, Bounds bounds, std::uint64_t seed,
                     std::vector<std::pair<std::string, double>> resolved_parameters)
    : algorithm_(std::move(algorithm)),
      bounds_(std::move(bounds)),
      seed_(seed),
      parameters_(std::move(resolved_parameters)),
      random_(seed) {
    validate_bounds(bounds_);
}

double Optimizer::parameter(const std::string& name) const {
    for (const auto& [key, value] : parameters_) {
        if (key == name) {
            return value;
        }
    }
    throw std::logic_error("optimizer '" + algorithm_ + "' has no parameter '" + name + "'");
}

void Optimizer::set_initial_guess(const std::vector<double>& x) {
    if (started_) {
        throw Error("set_initial_guess: must be called before the first ask()");
    }
    if (x.size() != dimension()) {
        throw Error("set_initial_guess: guess has " + std::to_string(x.size()) +
                    " coordinates, the bounds have " + std::to_string(dimension()));
    }
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!(x[i] >= bounds_.lower[i] && x[i] <= bounds_.upper[i])) {
            throw Error("set_initial_guess: x[" + std::to_string(i) + "] = " + format_number(x[i]) +
                        " lies outside [" + format_number(bounds_.lower[i]) + ", " +
                        format_number(bounds_.upper[i]) + "]");
        }
    }
    initial_guess_ = x;
}

std::vector<Candidate> Optimizer::ask() {
    std::vector<Candidate> batch;
    ask(batch);
    return batch;
}

void Optimizer::ask(std::vector<Candidate>& batch) {
    if (pending_.empty()) {
        if (finished()) {
            batch.clear();
            return;
        }
        propose(proposal_);
        started_ = true;
        const std::size_t count = proposal_.size();
        pending_.resize(count);
        for (std::size_t i = 0; i < count; ++i) {
            const std::vector<double>& x = proposal_[i];
            if (x.size() != dimension()) {
                throw std::logic_error(algorithm_ + " proposed a point of the wrong dimension");
            }
            for (std::size_t d = 0; d < x.size(); ++d) {
                if (!(x[d] >= bounds_.lower[d] && x[d] <= bounds_.upper[d])) {
                    throw std::logic_error(algorithm_ + " proposed a point outside the bounds");
                }
            }
            pending_[i].id = next_id_++;
            pending_[i].x.swap(proposal_[i]);
        }
        pending_costs_.assign(count, kInfinity);
        pending_told_.assign(count, 0);
        pending_told_count_ = 0;
    }
    batch.resize(pending_.size() - pending_told_count_);
    std::size_t next = 0;
    for (std::size_t i = 0; i < pending_.size(); ++i) {
        if (!pending_told_[i]) {
            batch[next].id = pending_[i].id;
            batch[next].x = pending_[i].x;  // copied into the existing storage
            ++next;
        }
    }
}

void Optimizer::tell(const std::vector<std::uint64_t>& ids, const std::vector<double>& costs) {
    if (ids.size() != costs.size()) {
        throw Error("tell: " + std::to_string(ids.size()) + " ids but " +
                    std::to_string(costs.size()) + " costs");
    }
    for (std::uint64_t id : ids) {
        if (id >= next_id_) {
            throw Error("tell: unknown candidate id " + std::to_string(id) +
                        " (never returned by ask)");
        }
    }
    const std::uint64_t first_pending = pending_.empty() ? next_id_ : pending_.front().id;
    for (std::size_t k = 0; k < ids.size(); ++k) {
        if (ids[k] < first_pending) {
            continue;  // late answer for an earlier iteration
        }
        const std::size_t index = static_cast<std::size_t>(ids[k] - first_pending);
        if (pending_told_[index]) {
            continue;  // duplicate: the first cost wins
        }
        pending_costs_[index] = std::isnan(costs[k]) ? kInfinity : costs[k];
        pending_told_[index] = 1;
        ++pending_told_count_;
        ++evaluations_;
    }
    if (!pending_.empty() && pending_told_count_ == pending_.size()) {
        complete_iteration();
    }
}

void Optimizer::complete_iteration() {
    bool improved = false;
    for (std::size_t i = 0; i < pending_.size(); ++i) {
        if (pending_costs_[i] < best_.cost) {
            best_.x = pending_[i].x;
            best_.cost = pending_costs_[i];
            improved = true;
        } else if (best_.x.empty()) {
            best_.x = pending_[i].x;  // every cost so far is +inf: still report a point
        }
    }
    const double mean_cost = absorb(pending_, pending_costs_);
    ++iteration_;
    if (improved) {
        last_improvement_iteration_ = iteration_;
    }
    history_.push_back({iteration_, evaluations_, best_.cost, mean_cost});
    // The point buffers go back to propose() for the next iteration.
    if (proposal_.size() < pending_.size()) {
        proposal_.resize(pending_.size());
    }
    for (std::size_t i = 0; i < pending_.size(); ++i) {
        proposal_[i].swap(pending_[i].x);
    }
    pending_.clear();
    pending_costs_.clear();
    pending_told_.clear();
    pending_told_count_ = 0;
}

std::vector<std::uint8_t> Optimizer::serialize() const {
    ByteWriter writer;
    write_snapshot(writer);
    return writer.release();
}

void Optimizer::write_snapshot(ByteWriter& writer) const {
    SnapshotArchive archive(writer);
    // A writing archive only reads the fields it is given (snapshot_archive.hpp).
    Optimizer& self = const_cast<Optimizer&>(*this);
    header_fields(archive, self.algorithm_, self.bounds_, self.seed_, self.parameters_);
    self.base_fields(archive);
    self.snapshot_fields(archive);
}

void Optimizer::base_fields(SnapshotArchive& archive) {
    archive.field(random_);
    archive.field(initial_guess_);
    archive.field(started_);
    archive.field(next_id_);
    archive.field(iteration_);
    archive.field(evaluations_);
    archive.field(last_improvement_iteration_);
    archive.field(best_.x);
    archive.field(best_.cost);
    archive.sequence(history_, 32, [&archive](IterationRecord& record) {
        archive.field(record.iteration);
        archive.field(record.evaluations);
        archive.field(record.best_cost);
        archive.field(record.mean_cost);
    });
    const std::uint64_t pending_count =
        archive.parallel_length(33, pending_, pending_costs_, pending_told_);
    if (archive.reading()) {
        pending_told_count_ = 0;
    }
    for (std::size_t i = 0; i < pending_count; ++i) {
        archive.field(pending_[i].id);
        archive.field(pending_[i].x);
        archive.field(pending_costs_[i]);
        archive.field(pending_told_[i]);
        if (archive.reading()) {
            const std::uint64_t expected_id = next_id_ - pending_count + i;
            if (pending_[i].x.size() != dimension() || pending_count > next_id_ ||
                pending_[i].id != expected_id) {
                throw Error("restore: corrupt pending candidate " + std::to_string(i));
            }
            pending_told_count_ += pending_told_[i] ? 1 : 0;
        }
    }
}

std::unique_ptr<Optimizer> Optimizer::restore(const std::vector<std::uint8_t>& bytes) {
    return restore(bytes, &make_optimizer);
}

std::unique_ptr<Optimizer> Optimizer::restore(const std::vector<std::uint8_t>& bytes,
                                              const Factory& make) {
    ByteReader reader(bytes);
    SnapshotArchive archive(reader);
    std::string algorithm;
    Bounds bounds;
    std::uint64_t seed = 0;
    std::vector<std::pair<std::string, double>> resolved;
    header_fields(archive, algorithm, bounds, seed, resolved);
    AlgorithmParameters parameters;
    for (const auto& [name, value] : resolved) {
        parameters[name] = value;  // a repeated name: the last wins
    }
    std::unique_ptr<Optimizer> optimizer = make(algorithm, bounds, seed, parameters);
    optimizer->base_fields(archive);
    optimizer->snapshot_fields(archive);
    reader.expect_end();
    return optimizer;
}

void validate_budget(const Budget& budget) {
    if (std::isnan(budget.max_wall_seconds) || budget.max_wall_seconds < 0.0) {
        throw Error("budget: max_wall_seconds must be >= 0 (0 or inf = unlimited), got " +
                    format_number(budget.max_wall_seconds));
    }
    if (std::isnan(budget.target_cost)) {
        throw Error("budget: target_cost must not be NaN (use -inf for no target)");
    }
}

const char* to_string(StopReason reason) {
    switch (reason) {
        case StopReason::none:
            return "none";
        case StopReason::target_cost:
            return "target_cost";
        case StopReason::max_evaluations:
            return "max_evaluations";
        case StopReason::max_iterations:
            return "max_iterations";
        case StopReason::stall:
            return "stall";
        case StopReason::max_wall_seconds:
            return "max_wall_seconds";
        case StopReason::cancelled:
            return "cancelled";
        case StopReason::finished:
            return "finished";
    }
    return "unknown";
}

StopReason check_stop(const Budget& budget, const Optimizer& optimizer, double elapsed_seconds) {
    if (budget.target_cost > -kInfinity && optimizer.iteration() > 0 &&
        optimizer.best().cost <= budget.target_cost) {
        return StopReason::target_cost;
    }
    if (budget.max_evaluations > 0 && optimizer.evaluations() >= budget.max_evaluations) {
        return StopReason::max_evaluations;
    }
    if (budget.max_iterations > 0 && optimizer.iteration() >= budget.max_iterations) {
        return StopReason::max_iterations;
    }
    if (budget.stall_iterations > 0 &&
        optimizer.iterations_without_improvement() >= budget.stall_iterations) {
        return StopReason::stall;
    }
    if (budget.max_wall_seconds > 0.0 && std::isfinite(budget.max_wall_seconds) &&
        elapsed_seconds >= budget.max_wall_seconds) {
        return StopReason::max_wall_seconds;
    }
    return StopReason::none;
}

}  // namespace trajswarm
