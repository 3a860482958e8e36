#include "protocol/wire.hpp"

#include "trajswarm/core/error.hpp"

namespace trajswarm::coordinator {

PlanRequestData from_wire(const trajswarm_idl::PlanRequest& r) {
    PlanRequestData d;
    d.request_id = r.request_id();
    d.client_id = r.client_id();
    d.scenario_yaml = r.scenario_yaml();
    d.robot_urdf = r.robot_urdf();
    d.acceleration_limits = r.acceleration_limits();
    d.torque_limits = r.torque_limits();
    d.algorithm = r.algorithm();
    d.parameter_names = r.parameter_names();
    d.parameter_values = r.parameter_values();
    d.seed = r.seed();
    d.max_evaluations = r.max_evaluations();
    d.max_iterations = r.max_iterations();
    d.max_wall_seconds = r.max_wall_seconds();
    d.target_cost = r.target_cost();
    d.stall_iterations = r.stall_iterations();
    d.cancel_token_digest = r.cancel_token_digest();
    return d;
}

trajswarm_idl::PlanRequest to_wire(const PlanRequestData& d) {
    trajswarm_idl::PlanRequest r;
    r.request_id(d.request_id);
    r.client_id(d.client_id);
    r.scenario_yaml(d.scenario_yaml);
    r.robot_urdf(d.robot_urdf);
    r.acceleration_limits(d.acceleration_limits);
    r.torque_limits(d.torque_limits);
    r.algorithm(d.algorithm);
    r.parameter_names(d.parameter_names);
    r.parameter_values(d.parameter_values);
    r.seed(d.seed);
    r.max_evaluations(d.max_evaluations);
    r.max_iterations(d.max_iterations);
    r.max_wall_seconds(d.max_wall_seconds);
    r.target_cost(d.target_cost);
    r.stall_iterations(d.stall_iterations);
    r.cancel_token_digest(d.cancel_token_digest);
    return r;
}

trajswarm_idl::CostBreakdown to_wire(const CostBreakdown& b) {
    trajswarm_idl::CostBreakdown w;
    w.execution_time(b.execution_time);
    w.joint_distance(b.joint_distance);
    w.cartesian_length(b.cartesian_length);
    w.singularity(b.singularity);
    w.obstacle(b.obstacle);
    w.unreachable_samples(static_cast<std::uint32_t>(b.unreachable_samples));
    w.joint_limit_samples(static_cast<std::uint32_t>(b.joint_limit_samples));
    w.colliding_samples(static_cast<std::uint32_t>(b.colliding_samples));
    w.uncertified_segments(static_cast<std::uint32_t>(b.uncertified_segments));
    w.penalty(b.penalty);
    w.min_clearance(b.min_clearance);
    w.min_manipulability(b.min_manipulability);
    w.feasible(b.feasible);
    return w;
}

CostBreakdown from_wire(const trajswarm_idl::CostBreakdown& w, double total) {
    CostBreakdown b;
    b.total = total;
    b.execution_time = w.execution_time();
    b.joint_distance = w.joint_distance();
    b.cartesian_length = w.cartesian_length();
    b.singularity = w.singularity();
    b.obstacle = w.obstacle();
    b.unreachable_samples = static_cast<int>(w.unreachable_samples());
    b.joint_limit_samples = static_cast<int>(w.joint_limit_samples());
    b.colliding_samples = static_cast<int>(w.colliding_samples());
    b.uncertified_segments = static_cast<int>(w.uncertified_segments());
    b.penalty = w.penalty();
    b.min_clearance = w.min_clearance();
    b.min_manipulability = w.min_manipulability();
    b.feasible = w.feasible();
    return b;
}

bool evaluation_results(const trajswarm_idl::EvaluationBatch& e,
                        std::vector<CostBreakdown>& results, std::string& problem) {
    const std::size_t n = e.candidate_ids().size();
    const std::size_t sizes[] = {e.totals().size(),
                                 e.execution_time().size(),
                                 e.joint_distance().size(),
                                 e.cartesian_length().size(),
                                 e.singularity().size(),
                                 e.obstacle().size(),
                                 e.unreachable_samples().size(),
                                 e.joint_limit_samples().size(),
                                 e.colliding_samples().size(),
                                 e.penalty().size(),
                                 e.min_clearance().size(),
                                 e.min_manipulability().size(),
                                 e.feasible().size(),
                                 e.uncertified_segments().size()};
    for (std::size_t size : sizes) {
        if (size != n) {
            problem = "a sequence has " + std::to_string(size) + " entries for " +
                      std::to_string(n) + " candidates";
            return false;
        }
    }
    results.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        CostBreakdown& b = results[i];
        b.total = e.totals()[i];
        b.execution_time = e.execution_time()[i];
        b.joint_distance = e.joint_distance()[i];
        b.cartesian_length = e.cartesian_length()[i];
        b.singularity = e.singularity()[i];
        b.obstacle = e.obstacle()[i];
        b.unreachable_samples = static_cast<int>(e.unreachable_samples()[i]);
        b.joint_limit_samples = static_cast<int>(e.joint_limit_samples()[i]);
        b.colliding_samples = static_cast<int>(e.colliding_samples()[i]);
        b.penalty = e.penalty()[i];
        b.min_clearance = e.min_clearance()[i];
        b.min_manipulability = e.min_manipulability()[i];
        b.feasible = e.feasible()[i];
        b.uncertified_segments = static_cast<int>(e.uncertified_segments()[i]);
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
