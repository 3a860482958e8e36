#include "trajswarm/planning/plan_session.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/error.hpp"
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

// Doubles as f64, counts as u64, the flag as u8, in the field list's order.
struct BreakdownWriter {
    ByteWriter& writer;
    void operator()(const char*, double value) const { writer.write_f64(value); }
    void operator()(const char*, int value) const {
        writer.write_u64(static_cast<std::uint64_t>(value));
    }
    void operator()(const char*, bool value) const { writer.write_u8(value ? 1 : 0); }
};

struct BreakdownReader {
    ByteReader& reader;
    void operator()(const char*, double& value) const { value = reader.read_f64(); }
    void operator()(const char*, int& value) const { value = static_cast<int>(reader.read_u64()); }
    void operator()(const char*, bool& value) const { value = reader.read_u8() != 0; }
};

// Counts as u64, seconds and costs as f64, in the field list's order.
struct BudgetWriter {
    ByteWriter& writer;
    void operator()(const char*, std::uint64_t value) const { writer.write_u64(value); }
    void operator()(const char*, double value) const { writer.write_f64(value); }
};

struct BudgetReader {
    ByteReader& reader;
    void operator()(const char*, std::uint64_t& value) const { value = reader.read_u64(); }
    void operator()(const char*, double& value) const { value = reader.read_f64(); }
};

void write_breakdown(ByteWriter& writer, const CostBreakdown& b) {
    visit_cost_breakdown_fields(b, BreakdownWriter{writer});
}

CostBreakdown read_breakdown(ByteReader& reader) {
    CostBreakdown b;
    visit_cost_breakdown_fields(b, BreakdownReader{reader});
    return b;
}

void write_vector3(ByteWriter& writer, const Eigen::Vector3d& v) {
    writer.write_f64_vector({v.x(), v.y(), v.z()});
}

Eigen::Vector3d read_vector3(ByteReader& reader) {
    const std::vector<double> v = reader.read_f64_vector();
    if (v.size() != 3) {
        throw Error("restore: corrupt plan session (path vector of " + std::to_string(v.size()) +
                    " entries)");
    }
    return Eigen::Vector3d(v[0], v[1], v[2]);
}

void write_path(ByteWriter& writer, const PathSpec& path) {
    writer.write_u64(path.imposed.size());
    for (const Pose& pose : path.imposed) {
        write_vector3(writer, pose.position);
        const Eigen::Quaterniond& q = pose.orientation;
        writer.write_f64_vector({q.w(), q.x(), q.y(), q.z()});
    }
    writer.write_u64(static_cast<std::uint64_t>(path.degree));
    writer.write_u64(static_cast<std::uint64_t>(path.free_control_points));
    write_vector3(writer, path.workspace_min);
    write_vector3(writer, path.workspace_max);
    writer.write_f64(path.weight_min);
    writer.write_f64(path.weight_max);
}

PathSpec read_path(ByteReader& reader) {
    PathSpec path;
    path.imposed.resize(reader.read_length(64));
    for (Pose& pose : path.imposed) {
        pose.position = read_vector3(reader);
        const std::vector<double> q = reader.read_f64_vector();
        if (q.size() != 4) {
            throw Error("restore: corrupt plan session (quaternion of " + std::to_string(q.size()) +
                        " entries)");
        }
        pose.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    }
    path.degree = static_cast<int>(reader.read_u64());
    path.free_control_points = static_cast<int>(reader.read_u64());
    path.workspace_min = read_vector3(reader);
    path.workspace_max = read_vector3(reader);
    path.weight_min = reader.read_f64();
    path.weight_max = reader.read_f64();
    return path;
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
    writer.write_u64(kSessionMagic);
    writer.write_u64(kSessionVersion);
    writer.write_string(spec_.algorithm);
    writer.write_u64(spec_.seed);
    writer.write_u64(spec_.parameters.size());
    for (const auto& [name, value] : spec_.parameters) {
        writer.write_string(name);
        writer.write_f64(value);
    }
    visit_budget_fields(spec_.budget, BudgetWriter{writer});
    writer.write_f64_vector(spec_.bounds.lower);
    writer.write_f64_vector(spec_.bounds.upper);
    writer.write_f64_vector(spec_.initial_guess);
    writer.write_u8(spec_.has_path ? 1 : 0);
    if (spec_.has_path) {
        write_path(writer, spec_.path);
    }

    const std::size_t engine = writer.begin_section();  // read back by read_string()
    optimizer_->write_snapshot(writer);
    writer.end_section(engine);
    writer.write_u64(static_cast<std::uint64_t>(stop_reason_));
    writer.write_u8(has_best_ ? 1 : 0);
    write_breakdown(writer, best_breakdown_);
    writer.write_u64(static_cast<std::uint64_t>(first_feasible_));
    writer.write_f64(elapsed_seconds_);
    writer.write_u64(told_.size());
    for (const auto& [id, result] : told_) {
        writer.write_u64(id);
        write_breakdown(writer, result);
    }
}

std::unique_ptr<PlanSession> PlanSession::restore(const std::vector<std::uint8_t>& bytes) {
    ByteReader reader(bytes);
    if (reader.read_u64() != kSessionMagic) {
        throw Error("restore: not a trajswarm plan session snapshot");
    }
    const std::uint64_t version = reader.read_u64();
    if (version != kSessionVersion && version != 1) {
        throw Error("restore: unsupported plan session version " + std::to_string(version));
    }
    std::unique_ptr<PlanSession> session(new PlanSession(Restoring{}));
    PlanSession& s = *session;
    s.spec_.algorithm = reader.read_string();
    s.spec_.seed = reader.read_u64();
    const std::uint64_t parameter_count = reader.read_length(16);
    for (std::uint64_t i = 0; i < parameter_count; ++i) {
        std::string name = reader.read_string();
        s.spec_.parameters[name] = reader.read_f64();
    }
    visit_budget_fields(s.spec_.budget, BudgetReader{reader});
    s.spec_.bounds.lower = reader.read_f64_vector();
    s.spec_.bounds.upper = reader.read_f64_vector();
    s.spec_.initial_guess = reader.read_f64_vector();
    if (version >= 2) {
        s.spec_.has_path = reader.read_u8() != 0;
        if (s.spec_.has_path) {
            s.spec_.path = read_path(reader);
        }
    }
    validate_budget(s.spec_.budget);

    const std::string engine = reader.read_string();
    s.optimizer_ =
        Optimizer::restore(std::vector<std::uint8_t>(engine.begin(), engine.end()),
                           plan_optimizer_factory(s.spec_.has_path ? &s.spec_.path : nullptr,
                                                  s.spec_.parameters, s.spec_.budget));
    const std::uint64_t reason = reader.read_u64();
    if (reason > static_cast<std::uint64_t>(StopReason::finished)) {
        throw Error("restore: corrupt plan session (stop reason " + std::to_string(reason) + ")");
    }
    s.has_best_ = reader.read_u8() != 0;
    s.best_breakdown_ = read_breakdown(reader);
    s.first_feasible_ = static_cast<std::int64_t>(reader.read_u64());
    s.elapsed_seconds_ = reader.read_f64();
    std::map<std::uint64_t, CostBreakdown> told;
    const std::uint64_t told_count = reader.read_length(113);
    for (std::uint64_t i = 0; i < told_count; ++i) {
        const std::uint64_t id = reader.read_u64();
        told.emplace(id, read_breakdown(reader));
    }
    reader.expect_end();

    s.stop_reason_ = static_cast<StopReason>(reason);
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
