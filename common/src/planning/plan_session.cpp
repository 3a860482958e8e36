#include "trajswarm/planning/plan_session.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/core/snapshot_archive.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/budget_fields.hpp"
#include "trajswarm/planning/coarse_to_fine.hpp"
#include "trajswarm/planning/plan_defaults.hpp"
#include "trajswarm/problem/cost_breakdown_fields.hpp"

namespace trajswarm {
namespace {

constexpr std::uint64_t kSessionMagic = 0x3153534e414c5054ULL;  // "TPLANSS1"
// 2: the path spec follows the initial guess (coarse-to-fine); 1 (without it) is still read.
constexpr std::uint64_t kSessionVersion = 2;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool has_stop_rule(const Budget& budget) {
    return budget.max_evaluations > 0 || budget.max_iterations > 0 ||
           (budget.max_wall_seconds > 0 && std::isfinite(budget.max_wall_seconds)) ||
           budget.stall_iterations > 0;
}

double cost_of(const CostBreakdown& result) {
    return std::isnan(result.total) ? kInfinity : result.total;
}

// A breakdown in its field list's order: doubles as f64, counts as u64, the flag as u8.
void breakdown_fields(SnapshotArchive& archive, CostBreakdown& breakdown) {
    visit_cost_breakdown_fields(breakdown, [&archive](const char*, auto& value) {
        using Value = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<Value, int>) {
            auto count = static_cast<std::uint64_t>(value);
            archive.field(count);
            value = static_cast<int>(count);
        } else {
            archive.field(value);
        }
    });
}

// An int stored as u64 (path degree and control-point count).
void int_field(SnapshotArchive& archive, int& value) {
    auto stored = static_cast<std::uint64_t>(value);
    archive.field(stored);
    value = static_cast<int>(stored);
}

// A fixed-size vector stored as an f64 vector of `size` entries; reading checks the size.
void fixed_vector_field(SnapshotArchive& archive, double* values, std::size_t size,
                        const char* what) {
    std::vector<double> stored(values, values + size);
    archive.field(stored);
    if (stored.size() != size) {
        throw Error(std::string("restore: corrupt plan session (") + what + " of " +
                    std::to_string(stored.size()) + " entries)");
    }
    std::copy(stored.begin(), stored.end(), values);
}

void path_fields(SnapshotArchive& archive, PathSpec& path) {
    archive.sequence(path.imposed, 64, [&archive](Pose& pose) {
        fixed_vector_field(archive, pose.position.data(), 3, "path vector");
        // Stored w, x, y, z (Eigen keeps x, y, z, w).
        double wxyz[4] = {pose.orientation.w(), pose.orientation.x(), pose.orientation.y(),
                          pose.orientation.z()};
        fixed_vector_field(archive, wxyz, 4, "quaternion");
        pose.orientation = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    });
    int_field(archive, path.degree);
    int_field(archive, path.free_control_points);
    fixed_vector_field(archive, path.workspace_min.data(), 3, "path vector");
    fixed_vector_field(archive, path.workspace_max.data(), 3, "path vector");
    archive.field(path.weight_min);
    archive.field(path.weight_max);
}

// The overrides as name, value pairs in name order.
void parameter_fields(SnapshotArchive& archive, AlgorithmParameters& parameters) {
    std::uint64_t count = parameters.size();
    archive.length(count, 16);
    if (!archive.reading()) {
        for (auto& [name, value] : parameters) {
            std::string key = name;
            archive.field(key);
            archive.field(value);
        }
        return;
    }
    for (std::uint64_t i = 0; i < count; ++i) {
        std::string name;
        archive.field(name);
        archive.field(parameters[name]);
    }
}

}  // namespace

PlanSession::PlanSession(const PlanSessionSpec& spec) : spec_(spec) {
    validate_budget(spec_.budget);
    if (!has_stop_rule(spec_.budget)) {
        throw Error(
            "plan: the budget sets no limit (max_evaluations, max_iterations, "
            "max_wall_seconds or stall_iterations)");
    }
    optimizer_ = make_plan_optimizer(spec_.algorithm, spec_.bounds, spec_.seed, spec_.parameters,
                                     spec_.budget, spec_.has_path ? &spec_.path : nullptr);
    if (!spec_.initial_guess.empty()) {
        optimizer_->set_initial_guess(spec_.initial_guess);
    }
    start_next_iteration();
    if (stop_reason_ == StopReason::max_evaluations) {
        throw Error("plan: max_evaluations (" + std::to_string(spec_.budget.max_evaluations) +
                    ") is smaller than the first batch of " + spec_.algorithm + " (" +
                    std::to_string(optimizer_->ask().size()) + " candidates)");
    }
}

PlanSession::~PlanSession() = default;

// Asks for the next iteration and applies the budget rule to it. Also used after restore: ask()
// hands out the same pending batch again until it is told.
void PlanSession::start_next_iteration() {
    told_.clear();
    batch_ = optimizer_->ask();
    const std::uint64_t max_evaluations = spec_.budget.max_evaluations;
    if (batch_.empty()) {
        stop_reason_ = StopReason::finished;
    } else if (max_evaluations > 0 && optimizer_->evaluations() + batch_.size() > max_evaluations) {
        stop_reason_ = StopReason::max_evaluations;
    }
    if (stopped()) {
        batch_.clear();
    }
}

std::vector<Candidate> PlanSession::pending() const {
    std::vector<Candidate> out;
    out.reserve(batch_.size() - told_.size());
    for (const Candidate& candidate : batch_) {
        if (told_.count(candidate.id) == 0) {
            out.push_back(candidate);
        }
    }
    return out;
}

bool PlanSession::tell(const std::vector<std::uint64_t>& ids,
                       const std::vector<CostBreakdown>& results, double elapsed_seconds,
                       const IterationCheck& check) {
    if (ids.size() != results.size()) {
        throw Error("PlanSession::tell: " + std::to_string(ids.size()) + " ids but " +
                    std::to_string(results.size()) + " results");
    }
    if (stopped()) {
        return false;
    }
    const std::uint64_t next_id = batch_.back().id + 1;  // ids are handed out in order
    for (std::uint64_t id : ids) {
        if (id >= next_id) {
            throw Error("PlanSession::tell: unknown candidate id " + std::to_string(id) +
                        " (never handed out)");
        }
    }
    const std::uint64_t first = batch_.front().id;
    for (std::size_t k = 0; k < ids.size(); ++k) {
        if (ids[k] >= first) {
            told_.emplace(ids[k], results[k]);  // a repeated id keeps the first result
        }
    }
    elapsed_seconds_ = elapsed_seconds;
    if (told_.size() < batch_.size()) {
        return false;
    }
    complete_iteration(elapsed_seconds, check);
    return true;
}

void PlanSession::complete_iteration(double elapsed_seconds, const IterationCheck& check) {
    // Track the best breakdown and the first feasible candidate exactly as the optimiser ranks:
    // candidate-id order, strict improvement, NaN as +inf.
    const std::uint64_t evaluations_before = optimizer_->evaluations();
    double best_cost = optimizer_->best().cost;
    bool has_point = !optimizer_->best().x.empty();
    std::vector<std::uint64_t> ids;
    std::vector<CostBreakdown> results;
    ids.reserve(told_.size());
    results.reserve(told_.size());
    for (const auto& [id, result] : told_) {  // std::map: id order
        ids.push_back(id);
        results.push_back(result);
    }
    if (check) {
        check(ids, results);
    }
    std::vector<double> costs;
    costs.reserve(results.size());
    for (std::size_t position = 0; position < results.size(); ++position) {
        const CostBreakdown& result = results[position];
        const double cost = cost_of(result);
        if (cost < best_cost || !has_point) {
            if (cost < best_cost) {
                best_cost = cost;
            }
            best_breakdown_ = result;
            has_best_ = true;
            has_point = true;
        }
        if (first_feasible_ < 0 && result.feasible) {
            first_feasible_ = static_cast<std::int64_t>(evaluations_before + position + 1);
        }
        costs.push_back(result.total);
    }
    optimizer_->tell(ids, costs);
    start_next_iteration();
    const StopReason rule = check_stop(spec_.budget, *optimizer_, elapsed_seconds);
    if (rule != StopReason::none) {
        stop_reason_ = rule;  // the runner checks these before the budget and an empty ask
        batch_.clear();
        told_.clear();
    }
}

StopReason PlanSession::check_wall_time(double elapsed_seconds) {
    if (stopped()) {
        return stop_reason_;
    }
    elapsed_seconds_ = elapsed_seconds;
    const double limit = spec_.budget.max_wall_seconds;
    if (limit > 0.0 && std::isfinite(limit) && elapsed_seconds >= limit) {
        stop_reason_ = StopReason::max_wall_seconds;
        batch_.clear();
        told_.clear();
    }
    return stop_reason_;
}

void PlanSession::cancel() {
    if (!stopped()) {
        stop_reason_ = StopReason::cancelled;
        batch_.clear();
        told_.clear();
    }
}

std::vector<std::uint8_t> PlanSession::serialize() const {
    ByteWriter writer;
    write_snapshot(writer);
    return writer.release();
}

void PlanSession::write_snapshot(ByteWriter& writer) const {
    SnapshotArchive archive(writer);
    std::map<std::uint64_t, CostBreakdown> told;
    // A writing archive only reads the fields (snapshot_archive.hpp).
    const_cast<PlanSession*>(this)->snapshot_fields(archive, told);
}

// The session's fields, listed once for both directions. Reading fills `told` (checked against
// the pending iteration by restore()); writing takes told_.
void PlanSession::snapshot_fields(SnapshotArchive& archive,
                                  std::map<std::uint64_t, CostBreakdown>& told) {
    std::uint64_t magic = kSessionMagic;
    archive.field(magic);
    if (magic != kSessionMagic) {
        throw Error("restore: not a trajswarm plan session snapshot");
    }
    std::uint64_t version = kSessionVersion;
    archive.field(version);
    if (version != kSessionVersion && version != 1) {
        throw Error("restore: unsupported plan session version " + std::to_string(version));
    }
    archive.field(spec_.algorithm);
    archive.field(spec_.seed);
    parameter_fields(archive, spec_.parameters);
    visit_budget_fields(spec_.budget,
                        [&archive](const char*, auto& value) { archive.field(value); });
    archive.field(spec_.bounds.lower);
    archive.field(spec_.bounds.upper);
    archive.field(spec_.initial_guess);
    if (version >= 2) {
        archive.field(spec_.has_path);
        if (spec_.has_path) {
            path_fields(archive, spec_.path);
        }
    }
    if (archive.reading()) {
        validate_budget(spec_.budget);
        const std::string engine = archive.reader().read_string();
        optimizer_ =
            Optimizer::restore(std::vector<std::uint8_t>(engine.begin(), engine.end()),
                               plan_optimizer_factory(spec_.has_path ? &spec_.path : nullptr,
                                                      spec_.parameters, spec_.budget));
    } else {
        const std::size_t engine = archive.writer().begin_section();  // read by read_string()
        optimizer_->write_snapshot(archive.writer());
        archive.writer().end_section(engine);
    }
    auto reason = static_cast<std::uint64_t>(stop_reason_);
    archive.field(reason);
    if (reason > static_cast<std::uint64_t>(StopReason::finished)) {
        throw Error("restore: corrupt plan session (stop reason " + std::to_string(reason) + ")");
    }
    stop_reason_ = static_cast<StopReason>(reason);
    archive.field(has_best_);
    breakdown_fields(archive, best_breakdown_);
    auto first_feasible = static_cast<std::uint64_t>(first_feasible_);
    archive.field(first_feasible);
    first_feasible_ = static_cast<std::int64_t>(first_feasible);
    archive.field(elapsed_seconds_);
    std::map<std::uint64_t, CostBreakdown>& results = archive.reading() ? told : told_;
    std::uint64_t count = results.size();
    archive.length(count, 113);
    if (!archive.reading()) {
        for (auto& [id, result] : results) {
            std::uint64_t key = id;
            archive.field(key);
            breakdown_fields(archive, result);
        }
        return;
    }
    for (std::uint64_t i = 0; i < count; ++i) {
        std::uint64_t id = 0;
        archive.field(id);
        CostBreakdown result;
        breakdown_fields(archive, result);
        results.emplace(id, result);  // a repeated id: the first wins
    }
}

std::unique_ptr<PlanSession> PlanSession::restore(const std::vector<std::uint8_t>& bytes) {
    ByteReader reader(bytes);
    std::unique_ptr<PlanSession> session(new PlanSession(Restoring{}));
    PlanSession& s = *session;
    std::map<std::uint64_t, CostBreakdown> told;
    SnapshotArchive archive(reader);
    s.snapshot_fields(archive, told);
    reader.expect_end();

    if (!s.stopped()) {
        s.batch_ = s.optimizer_->ask();
        if (s.batch_.empty()) {
            throw Error("restore: corrupt plan session (running, but nothing to evaluate)");
        }
        for (const auto& [id, result] : told) {
            if (id < s.batch_.front().id || id > s.batch_.back().id) {
                throw Error("restore: corrupt plan session (result for candidate " +
                            std::to_string(id) + " outside the pending iteration)");
            }
        }
        s.told_ = std::move(told);
    }
    return session;
}

}  // namespace trajswarm
