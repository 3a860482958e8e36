#include "protocol/wire.hpp"

#include <array>
#include <cstddef>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/cost_breakdown_fields.hpp"

namespace trajswarm::coordinator {
namespace {

// trajswarm_idl::CostBreakdown declares CostBreakdown's fields in the order of their one list
// (cost_breakdown_fields.hpp), so a breakdown converts through the record's CDR form: the list is
// visited into it (or out of it) and the generated code reads (or wrote) it. No field is named
// here; a record that disagrees with the list in size is an error, not a misread.
class BreakdownCdr {
    // 9 doubles, 4 counts and a flag: 89 bytes with the doubles' alignment.
    std::array<char, 128> bytes_{};
    eprosima::fastcdr::FastBuffer buffer_{bytes_.data(), bytes_.size()};

  public:
    eprosima::fastcdr::Cdr cdr{buffer_};  // after the buffer it writes to

    void write(double value) { cdr << value; }
    void write(int count) { cdr << static_cast<std::uint32_t>(count); }
    void write(bool flag) { cdr << flag; }
    void read(double& value) { cdr >> value; }
    void read(int& count) {
        std::uint32_t wire = 0;
        cdr >> wire;
        count = static_cast<int>(wire);
    }
    void read(bool& flag) { cdr >> flag; }

    // Back to the start for reading; the number of bytes written.
    std::size_t rewind() {
        const std::size_t written = cdr.getSerializedDataLength();
        cdr.reset();
        return written;
    }
    void check_read(std::size_t written) const {
        if (cdr.getSerializedDataLength() != written) {
            throw Error("trajswarm_idl::CostBreakdown does not match cost_breakdown_fields.hpp (" +
                        std::to_string(cdr.getSerializedDataLength()) + " bytes read of " +
                        std::to_string(written) + ")");
        }
    }
};

// Each field of a request with its wire field, for both directions (`Data` and `Wire` are const
// on the side that is read).
template <typename Data, typename Wire, typename Copy>
void pair_request_fields(Data& d, Wire& r, Copy copy) {
    copy(d.request_id, r.request_id());
    copy(d.client_id, r.client_id());
    copy(d.scenario_yaml, r.scenario_yaml());
    copy(d.robot_urdf, r.robot_urdf());
    copy(d.acceleration_limits, r.acceleration_limits());
    copy(d.torque_limits, r.torque_limits());
    copy(d.algorithm, r.algorithm());
    copy(d.parameter_names, r.parameter_names());
    copy(d.parameter_values, r.parameter_values());
    copy(d.seed, r.seed());
    copy(d.max_evaluations, r.max_evaluations());
    copy(d.max_iterations, r.max_iterations());
    copy(d.max_wall_seconds, r.max_wall_seconds());
    copy(d.target_cost, r.target_cost());
    copy(d.stall_iterations, r.stall_iterations());
    copy(d.cancel_token_digest, r.cancel_token_digest());
}

}  // namespace

PlanRequestData from_wire(const trajswarm_idl::PlanRequest& r) {
    PlanRequestData d;
    pair_request_fields(d, r, [](auto& value, const auto& wire) { value = wire; });
    return d;
}

trajswarm_idl::PlanRequest to_wire(const PlanRequestData& d) {
    trajswarm_idl::PlanRequest r;
    pair_request_fields(d, r, [](const auto& value, auto& wire) { wire = value; });
    return r;
}

trajswarm_idl::CostBreakdown to_wire(const CostBreakdown& b) {
    BreakdownCdr form;
    visit_cost_breakdown_fields(b, [&](const char*, const auto& value) { form.write(value); });
    const std::size_t written = form.rewind();
    trajswarm_idl::CostBreakdown w;
    w.deserialize(form.cdr);
    form.check_read(written);
    return w;
}

CostBreakdown from_wire(const trajswarm_idl::CostBreakdown& w) {
    BreakdownCdr form;
    w.serialize(form.cdr);
    const std::size_t written = form.rewind();
    CostBreakdown b;
    visit_cost_breakdown_fields(b, [&](const char*, auto& value) { form.read(value); });
    form.check_read(written);
    return b;
}

bool evaluation_results(const trajswarm_idl::EvaluationBatch& e,
                        std::vector<CostBreakdown>& results, std::string& problem) {
    const std::size_t n = e.candidate_ids().size();
    if (e.costs().size() != n) {
        problem = "costs has " + std::to_string(e.costs().size()) + " entries for " +
                  std::to_string(n) + " candidates";
        return false;
    }
    results.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        results[i] = from_wire(e.costs()[i]);
    }
    return true;
}

const char* state_name(trajswarm_idl::PlanState state) {
    switch (state) {
        case trajswarm_idl::RECEIVED:
            return "RECEIVED";
        case trajswarm_idl::ACCEPTED:
            return "ACCEPTED";
        case trajswarm_idl::REJECTED:
            return "REJECTED";
        case trajswarm_idl::WAITING_FOR_WORKERS:
            return "WAITING_FOR_WORKERS";
        case trajswarm_idl::RUNNING:
            return "RUNNING";
        case trajswarm_idl::SUCCEEDED:
            return "SUCCEEDED";
        case trajswarm_idl::FAILED:
            return "FAILED";
        case trajswarm_idl::CANCELLED:
            return "CANCELLED";
    }
    return "UNKNOWN";
}

bool is_duplicate_rejection(const trajswarm_idl::PlanStatus& status) {
    return status.state() == trajswarm_idl::REJECTED &&
           status.reason().rfind(kDuplicateReasonPrefix, 0) == 0;
}

bool is_terminal(trajswarm_idl::PlanState state) {
    return state == trajswarm_idl::REJECTED || state == trajswarm_idl::SUCCEEDED ||
           state == trajswarm_idl::FAILED || state == trajswarm_idl::CANCELLED;
}

trajswarm_idl::BestTrajectory best_trajectory_message(const std::string& request_id,
                                                      std::uint64_t iteration,
                                                      std::uint64_t evaluations, double cost,
                                                      const CostBreakdown& breakdown,
                                                      const std::vector<double>& decision,
                                                      const ExportedTrajectory& trajectory) {
    trajswarm_idl::BestTrajectory m;
    m.request_id(request_id);
    m.iteration(iteration);
    m.evaluations(evaluations);
    m.cost(cost);
    m.breakdown(to_wire(breakdown));
    m.decision(decision);
    const std::size_t rows = trajectory.rows.size();
    std::vector<double> times, joints, positions, quaternions;
    times.reserve(rows);
    joints.reserve(6 * rows);
    positions.reserve(3 * rows);
    quaternions.reserve(4 * rows);
    for (const TrajectoryRow& row : trajectory.rows) {
        times.push_back(row.t);
        joints.insert(joints.end(), row.q.begin(), row.q.end());
        positions.insert(positions.end(), {row.position.x(), row.position.y(), row.position.z()});
        quaternions.insert(quaternions.end(), {row.orientation.w(), row.orientation.x(),
                                               row.orientation.y(), row.orientation.z()});
    }
    m.times(std::move(times));
    m.joints(std::move(joints));
    m.positions(std::move(positions));
    m.quaternions(std::move(quaternions));
    const NurbsCurve& curve = trajectory.curve;
    m.degree(static_cast<std::uint32_t>(curve.degree()));
    m.knots(curve.knots());
    std::vector<double> points;
    points.reserve(3 * curve.control_points().size());
    for (const Eigen::Vector3d& p : curve.control_points()) {
        points.insert(points.end(), {p.x(), p.y(), p.z()});
    }
    m.control_points(std::move(points));
    m.weights(curve.weights());
    return m;
}

trajswarm_idl::PlanSummary summary_of(const PlanSession& session, double wall_seconds,
                                      double evaluation_seconds, std::uint32_t worker_threads) {
    const Optimizer& optimizer = session.optimizer();
    trajswarm_idl::PlanSummary s;
    s.stop_reason(to_string(session.stop_reason()));
    s.decision(optimizer.best().x);
    s.best_cost(optimizer.best().cost);
    s.evaluations_to_first_feasible(session.evaluations_to_first_feasible());
    s.wall_seconds(wall_seconds);
    s.evaluation_seconds(evaluation_seconds);
    s.worker_threads(worker_threads);
    std::vector<std::string> names;
    std::vector<double> values;
    for (const auto& [name, value] : optimizer.parameters()) {
        names.push_back(name);
        values.push_back(value);
    }
    s.parameter_names(std::move(names));
    s.parameter_values(std::move(values));
    std::vector<std::uint64_t> evaluations;
    std::vector<double> best, mean;
    for (const IterationRecord& record : optimizer.history()) {
        evaluations.push_back(record.evaluations);
        best.push_back(record.best_cost);
        mean.push_back(record.mean_cost);
    }
    s.history_evaluations(std::move(evaluations));
    s.history_best_cost(std::move(best));
    s.history_mean_cost(std::move(mean));
    return s;
}

std::vector<IterationRecord> history_of(const trajswarm_idl::PlanSummary& s) {
    const std::size_t n = s.history_evaluations().size();
    if (s.history_best_cost().size() != n || s.history_mean_cost().size() != n) {
        throw Error("plan summary: history sequences of different lengths");
    }
    std::vector<IterationRecord> history(n);
    for (std::size_t i = 0; i < n; ++i) {
        history[i].iteration = i + 1;
        history[i].evaluations = s.history_evaluations()[i];
        history[i].best_cost = s.history_best_cost()[i];
        history[i].mean_cost = s.history_mean_cost()[i];
    }
    return history;
}

StopReason stop_reason_from_string(const std::string& name) {
    for (StopReason reason :
         {StopReason::target_cost, StopReason::max_evaluations, StopReason::max_iterations,
          StopReason::stall, StopReason::max_wall_seconds, StopReason::cancelled,
          StopReason::finished}) {
        if (name == to_string(reason)) {
            return reason;
        }
    }
    return StopReason::none;
}

}  // namespace trajswarm::coordinator
