#include "trajswarm/dds/wire_bounds.hpp"

#include <cstddef>
#include <vector>

namespace trajswarm::dds {
namespace {

using namespace trajswarm_idl;

// Collects the first violated bound.
class Check {
  public:
    Check& text(const char* name, const std::string& value, std::size_t bound) {
        if (problem_.empty() && value.size() > bound) {
            problem_ = std::string(name) + ": " + std::to_string(value.size()) +
                       " characters, at most " + std::to_string(bound);
        }
        return *this;
    }
    template <typename Element>
    Check& sequence(const char* name, const std::vector<Element>& value, std::size_t bound) {
        if (problem_.empty() && value.size() > bound) {
            problem_ = std::string(name) + ": " + std::to_string(value.size()) +
                       " entries, at most " + std::to_string(bound);
        }
        return *this;
    }
    Check& texts(const char* name, const std::vector<std::string>& values, std::size_t count,
                 std::size_t bound) {
        sequence(name, values, count);
        for (const std::string& value : values) {
            text(name, value, bound);
        }
        return *this;
    }
    std::string result() const { return problem_; }

  private:
    std::string problem_;
};

Check summary_check(Check check, const PlanSummary& s) {
    return check.text("summary.stop_reason", s.stop_reason(), LABEL_MAX)
        .sequence("summary.decision", s.decision(), DIMENSION_MAX)
        .texts("summary.parameter_names", s.parameter_names(), PARAMETERS_MAX, LABEL_MAX)
        .sequence("summary.parameter_values", s.parameter_values(), PARAMETERS_MAX)
        .sequence("summary.history_evaluations", s.history_evaluations(), HISTORY_MAX)
        .sequence("summary.history_best_cost", s.history_best_cost(), HISTORY_MAX)
        .sequence("summary.history_mean_cost", s.history_mean_cost(), HISTORY_MAX);
}

}  // namespace

std::string bound_violation(const PlanRequest& s) {
    return Check()
        .text("request_id", s.request_id(), ID_MAX)
        .text("client_id", s.client_id(), ID_MAX)
        .text("scenario_yaml", s.scenario_yaml(), TEXT_MAX)
        .text("robot_urdf", s.robot_urdf(), TEXT_MAX)
        .sequence("acceleration_limits", s.acceleration_limits(), JOINTS_MAX)
        .text("algorithm", s.algorithm(), LABEL_MAX)
        .texts("parameter_names", s.parameter_names(), PARAMETERS_MAX, LABEL_MAX)
        .sequence("parameter_values", s.parameter_values(), PARAMETERS_MAX)
        .sequence("torque_limits", s.torque_limits(), JOINTS_MAX)
        .text("cancel_token_digest", s.cancel_token_digest(), TOKEN_MAX)
        .result();
}

std::string bound_violation(const PlanStatus& s) {
    return summary_check(Check()
                             .text("request_id", s.request_id(), ID_MAX)
                             .text("reason", s.reason(), REASON_MAX)
                             .text("client_id", s.client_id(), ID_MAX),
                         s.summary())
        .result();
}

std::string bound_violation(const Problem& s) {
    return Check()
        .text("request_id", s.request_id(), ID_MAX)
        .text("scenario_yaml", s.scenario_yaml(), TEXT_MAX)
        .text("robot_urdf", s.robot_urdf(), TEXT_MAX)
        .sequence("acceleration_limits", s.acceleration_limits(), JOINTS_MAX)
        .sequence("torque_limits", s.torque_limits(), JOINTS_MAX)
        .result();
}

std::string bound_violation(const CandidateBatch& s) {
    return Check()
        .text("request_id", s.request_id(), ID_MAX)
        .text("assigned_worker", s.assigned_worker(), ID_MAX)
        .sequence("candidate_ids", s.candidate_ids(), BATCH_CANDIDATES_MAX)
        .sequence("values", s.values(), BATCH_VALUES_MAX)
        .result();
}

std::string bound_violation(const EvaluationBatch& s) {
    constexpr std::size_t n = BATCH_CANDIDATES_MAX;
    return Check()
        .text("request_id", s.request_id(), ID_MAX)
        .text("worker_id", s.worker_id(), ID_MAX)
        .sequence("candidate_ids", s.candidate_ids(), n)
        .sequence("costs", s.costs(), n)
        .result();
}

std::string bound_violation(const Progress& s) {
    return Check().text("request_id", s.request_id(), ID_MAX).result();
}

std::string bound_violation(const BestTrajectory& s) {
    return Check()
        .text("request_id", s.request_id(), ID_MAX)
        .sequence("decision", s.decision(), DIMENSION_MAX)
        .sequence("times", s.times(), TRAJECTORY_ROWS_MAX)
        .sequence("joints", s.joints(), TRAJECTORY_JOINTS_MAX)
        .sequence("positions", s.positions(), TRAJECTORY_POSITIONS_MAX)
        .sequence("quaternions", s.quaternions(), TRAJECTORY_QUATERNIONS_MAX)
        .sequence("knots", s.knots(), CURVE_VALUES_MAX)
        .sequence("control_points", s.control_points(), CURVE_VALUES_MAX)
        .sequence("weights", s.weights(), CURVE_VALUES_MAX)
        .result();
}

std::string bound_violation(const CancelRequest& s) {
    return Check()
        .text("request_id", s.request_id(), ID_MAX)
        .text("client_id", s.client_id(), ID_MAX)
        .text("cancel_token", s.cancel_token(), TOKEN_MAX)
        .result();
}

std::string bound_violation(const WorkerStatus& s) {
    return Check()
        .text("worker_id", s.worker_id(), ID_MAX)
        .text("state", s.state(), LABEL_MAX)
        .result();
}

std::string truncated(std::string text, std::size_t bound) {
    if (text.size() > bound) {
        constexpr char kEllipsis[] = "...";
        text.resize(bound >= 3 ? bound - 3 : bound);
        if (bound >= 3)
            text += kEllipsis;
    }
    return text;
}

}  // namespace trajswarm::dds
