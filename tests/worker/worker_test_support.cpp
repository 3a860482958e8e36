#include "worker_test_support.hpp"

#include <cstring>

#ifndef TRAJSWARM_CLI_PATH
#error "TRAJSWARM_CLI_PATH must name the trajswarm executable"
#endif

namespace trajswarm::worker::test {

namespace {

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

void check(std::vector<std::string>& differences, bool equal, const std::string& what) {
    if (!equal)
        differences.push_back(what);
}

}  // namespace

std::vector<std::string> worker_command(int domain, int threads, const std::string& name) {
    return {TRAJSWARM_CLI_PATH,     "worker", "--threads", std::to_string(threads), "--domain",
            std::to_string(domain), "--name", name};
}

ReferenceProblem::ReferenceProblem(const std::string& scenario_path)
    : sources(read_scenario_sources(scenario_path)),
      scenario(build_scenario(sources)),
      model(scenario) {}

trajswarm_idl::Problem make_problem(const std::string& request_id, std::uint64_t revision,
                                    const ReferenceProblem& reference) {
    trajswarm_idl::Problem problem;
    problem.request_id(request_id);
    problem.revision(revision);
    problem.scenario_yaml(reference.sources.yaml);
    problem.robot_urdf(reference.sources.urdf_xml);
    problem.acceleration_limits(reference.sources.acceleration_limits);
    problem.dimension(static_cast<std::uint32_t>(reference.model.dimension()));
    problem.torque_limits(reference.sources.torque_limits);
    return problem;
}

std::vector<std::vector<double>> random_candidates(const CostModel& model, Random& random,
                                                   std::size_t count, bool with_guess) {
    const auto& lower = model.path().lower_bounds();
    const auto& upper = model.path().upper_bounds();
    std::vector<std::vector<double>> candidates;
    for (std::size_t c = 0; c < count; ++c) {
        std::vector<double> x(static_cast<std::size_t>(model.dimension()));
        if (with_guess && c == 0) {
            const Eigen::VectorXd guess = model.path().initial_guess();
            x.assign(guess.data(), guess.data() + guess.size());
        } else {
            for (Eigen::Index d = 0; d < lower.size(); ++d)
                x[static_cast<std::size_t>(d)] = random.uniform(lower[d], upper[d]);
        }
        candidates.push_back(std::move(x));
    }
    return candidates;
}

trajswarm_idl::CandidateBatch make_batch(const std::string& request_id, std::uint64_t revision,
                                         std::uint64_t batch_id, const std::string& assigned,
                                         const std::vector<std::vector<double>>& candidates,
                                         std::uint64_t first_candidate_id) {
    trajswarm_idl::CandidateBatch batch;
    batch.request_id(request_id);
    batch.problem_revision(revision);
    batch.iteration(batch_id / 10);
    batch.batch_id(batch_id);
    batch.assigned_worker(assigned);
    batch.dimension(candidates.empty() ? 0 : static_cast<std::uint32_t>(candidates[0].size()));
    for (std::size_t c = 0; c < candidates.size(); ++c) {
        // Not consecutive and not sorted, so that an answer in another order would show.
        batch.candidate_ids().push_back(first_candidate_id + 7 * (candidates.size() - c));
        batch.values().insert(batch.values().end(), candidates[c].begin(), candidates[c].end());
    }
    return batch;
}

std::vector<std::string> check_evaluation(const trajswarm_idl::EvaluationBatch& got,
                                          const trajswarm_idl::CandidateBatch& sent,
                                          const CostModel& model,
                                          const std::string& expected_worker) {
    std::vector<std::string> d;
    check(d, got.request_id() == sent.request_id(), "request_id");
    check(d, got.problem_revision() == sent.problem_revision(), "problem_revision");
    check(d, got.iteration() == sent.iteration(), "iteration");
    check(d, got.batch_id() == sent.batch_id(), "batch_id");
    check(d, got.worker_id() == expected_worker, "worker_id '" + got.worker_id() + "'");
    check(d, got.candidate_ids() == sent.candidate_ids(), "candidate_ids");
    check(d, got.evaluation_seconds() > 0 && got.evaluation_seconds() < 60,
          "evaluation_seconds " + std::to_string(got.evaluation_seconds()));
    const std::size_t n = sent.candidate_ids().size();
    const bool sizes = got.costs().size() == n;
    check(d, sizes, "costs length");
    if (!sizes)
        return d;
    CostWorkspace workspace(model);
    const std::size_t dimension = sent.dimension();
    for (std::size_t i = 0; i < n; ++i) {
        const CostBreakdown expected =
            evaluate(model, sent.values().data() + i * dimension, workspace);
        const trajswarm_idl::CostBreakdown& got_cost = got.costs()[i];
        const std::string at = "[" + std::to_string(i) + "]";
        check(d, same_bits(got_cost.total(), expected.total), "totals" + at);
        check(d, same_bits(got_cost.execution_time(), expected.execution_time),
              "execution_time" + at);
        check(d, same_bits(got_cost.joint_distance(), expected.joint_distance),
              "joint_distance" + at);
        check(d, same_bits(got_cost.cartesian_length(), expected.cartesian_length),
              "cartesian_length" + at);
        check(d, same_bits(got_cost.singularity(), expected.singularity), "singularity" + at);
        check(d, same_bits(got_cost.obstacle(), expected.obstacle), "obstacle" + at);
        check(d,
              got_cost.unreachable_samples() ==
                  static_cast<std::uint32_t>(expected.unreachable_samples),
              "unreachable_samples" + at);
        check(d,
              got_cost.joint_limit_samples() ==
                  static_cast<std::uint32_t>(expected.joint_limit_samples),
              "joint_limit_samples" + at);
        check(
            d,
            got_cost.colliding_samples() == static_cast<std::uint32_t>(expected.colliding_samples),
            "colliding_samples" + at);
        check(d, same_bits(got_cost.penalty(), expected.penalty), "penalty" + at);
        check(d, same_bits(got_cost.min_clearance(), expected.min_clearance), "min_clearance" + at);
        check(d, same_bits(got_cost.min_manipulability(), expected.min_manipulability),
              "min_manipulability" + at);
        check(d, got_cost.feasible() == expected.feasible, "feasible" + at);
        check(d,
              got_cost.uncertified_segments() ==
                  static_cast<std::uint32_t>(expected.uncertified_segments),
              "uncertified_segments" + at);
    }
    return d;
}

EvaluationCollector::EvaluationCollector(dds::ParticipantHandle participant)
    : reader_(std::move(participant)) {}

void EvaluationCollector::collect_until(
    const std::set<std::pair<std::string, std::uint64_t>>& expected, milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    auto missing = expected;
    for (const auto& evaluation : received_)
        missing.erase({evaluation.request_id(), evaluation.batch_id()});
    while (!missing.empty() && Clock::now() < deadline) {
        auto evaluation = reader_.take(milliseconds(50));
        if (!evaluation)
            continue;
        missing.erase({evaluation->request_id(), evaluation->batch_id()});
        received_.push_back(std::move(*evaluation));
    }
}

void EvaluationCollector::collect_for(milliseconds duration) {
    const auto deadline = Clock::now() + duration;
    while (Clock::now() < deadline) {
        if (auto evaluation = reader_.take(milliseconds(20)))
            received_.push_back(std::move(*evaluation));
    }
}

std::vector<const trajswarm_idl::EvaluationBatch*> EvaluationCollector::answers(
    const std::string& request_id, std::uint64_t batch_id) const {
    std::vector<const trajswarm_idl::EvaluationBatch*> out;
    for (const auto& evaluation : received_)
        if (evaluation.request_id() == request_id && evaluation.batch_id() == batch_id)
            out.push_back(&evaluation);
    return out;
}

TestCoordinator::TestCoordinator(int domain)
    : participant([domain] {
          dds::DdsSettings settings;
          settings.domain = domain;
          return dds::make_participant(settings, "test coordinator");
      }()),
      problems(participant),
      batches(participant),
      evaluations(participant),
      statuses(participant) {}

StatusLog::StatusLog(dds::ParticipantHandle participant)
    : reader_(std::move(participant),
              [this](dds::InstanceEvent<trajswarm_idl::WorkerStatus>&& event) {
                  on_event(std::move(event));
              }) {}

void StatusLog::on_event(dds::InstanceEvent<trajswarm_idl::WorkerStatus>&& event) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (event.kind == dds::InstanceEventKind::kSample) {
        samples_[event.key].push_back(std::move(event.sample));
    } else if (event.kind == dds::InstanceEventKind::kDisposed) {
        disposed_.insert(event.key);
    }
}

std::vector<trajswarm_idl::WorkerStatus> StatusLog::samples(const std::string& worker_id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = samples_.find(worker_id);
    return it == samples_.end() ? std::vector<trajswarm_idl::WorkerStatus>{} : it->second;
}

bool StatusLog::disposed(const std::string& worker_id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return disposed_.count(worker_id) > 0;
}

}  // namespace trajswarm::worker::test
