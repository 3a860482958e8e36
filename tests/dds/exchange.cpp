#include "exchange.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <thread>

#include "child_process.hpp"
#include "socket_audit.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"

namespace trajswarm::dds::test {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::uint64_t mix(std::uint64_t x) {  // splitmix64
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// A full-mantissa value in [-4, 4), different for every (stream, index).
double value_at(std::uint64_t stream, std::uint64_t index) {
    const std::uint64_t bits = mix(mix(stream) ^ (index * 0x100000001B3ull));
    return (static_cast<double>(bits >> 11) * 0x1.0p-53 - 0.5) * 8.0;
}

double from_bits(std::uint64_t bits) {
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

std::vector<double> values(std::uint64_t stream, std::size_t count) {
    std::vector<double> out(count);
    for (std::size_t i = 0; i < count; ++i)
        out[i] = value_at(stream, i);
    return out;
}

// A text of about `bytes` characters with multi-byte UTF-8 in it.
std::string text(const std::string& tag, std::size_t bytes) {
    std::string out;
    for (std::size_t line = 0; out.size() < bytes; ++line) {
        out += tag + "_" + std::to_string(line) + ": [" + std::to_string(value_at(line, 1)) +
               ", 90\xC2\xB0, \xC3\xBC]\n";
    }
    return out;
}

trajswarm_idl::CostBreakdown make_breakdown(std::uint64_t stream) {
    trajswarm_idl::CostBreakdown b;
    b.total(value_at(stream, 7));
    b.execution_time(value_at(stream, 0));
    b.joint_distance(value_at(stream, 1));
    b.cartesian_length(value_at(stream, 2));
    b.singularity(value_at(stream, 3));
    b.obstacle(value_at(stream, 4));
    b.unreachable_samples(static_cast<std::uint32_t>(mix(stream) % 7));
    b.joint_limit_samples(static_cast<std::uint32_t>(mix(stream + 1) % 5));
    b.colliding_samples(3);
    b.uncertified_segments(static_cast<std::uint32_t>(mix(stream + 2) % 4));
    b.penalty(value_at(stream, 5));
    b.min_clearance(std::numeric_limits<double>::infinity());
    b.min_manipulability(value_at(stream, 6));
    b.feasible(true);
    return b;
}

void compare(std::vector<std::string>& diffs, const char* field, bool equal) {
    if (!equal)
        diffs.emplace_back(field);
}

bool same(const trajswarm_idl::CostBreakdown& a, const trajswarm_idl::CostBreakdown& b) {
    return same_bits(a.total(), b.total()) && same_bits(a.execution_time(), b.execution_time()) &&
           same_bits(a.joint_distance(), b.joint_distance()) &&
           same_bits(a.cartesian_length(), b.cartesian_length()) &&
           same_bits(a.singularity(), b.singularity()) && same_bits(a.obstacle(), b.obstacle()) &&
           a.unreachable_samples() == b.unreachable_samples() &&
           a.joint_limit_samples() == b.joint_limit_samples() &&
           a.colliding_samples() == b.colliding_samples() &&
           a.uncertified_segments() == b.uncertified_segments() &&
           same_bits(a.penalty(), b.penalty()) && same_bits(a.min_clearance(), b.min_clearance()) &&
           same_bits(a.min_manipulability(), b.min_manipulability()) &&
           a.feasible() == b.feasible();
}

std::string join(const std::vector<std::string>& parts) {
    std::string out;
    for (const auto& part : parts)
        out += (out.empty() ? "" : ", ") + part;
    return out;
}

milliseconds remaining(Clock::time_point deadline) {
    return std::max(milliseconds(0),
                    std::chrono::duration_cast<milliseconds>(deadline - Clock::now()));
}

}  // namespace

trajswarm_idl::Problem make_problem(const std::string& request_id, std::uint64_t revision,
                                    std::uint32_t dimension) {
    trajswarm_idl::Problem problem;
    problem.request_id(request_id);
    problem.revision(revision);
    problem.scenario_yaml(text(request_id + "_scenario_r" + std::to_string(revision), 4000));
    problem.robot_urdf(text("<link name=\"link", 30000));
    problem.acceleration_limits(values(revision, 6));
    problem.dimension(dimension);
    problem.torque_limits(values(500 + revision, 6));
    return problem;
}

trajswarm_idl::BestTrajectory make_best_trajectory(const std::string& request_id,
                                                   std::uint32_t samples) {
    trajswarm_idl::BestTrajectory best;
    best.request_id(request_id);
    best.iteration(1234);
    best.evaluations(98765);
    best.cost(value_at(42, 0));
    best.breakdown(make_breakdown(43));
    best.decision(values(44, 40));
    std::vector<double> times(samples);
    for (std::uint32_t i = 0; i < samples; ++i)
        times[i] = 0.004 * i;
    best.times(times);
    best.joints(values(45, 6 * std::size_t{samples}));
    best.positions(values(46, 3 * std::size_t{samples}));
    best.quaternions(values(47, 4 * std::size_t{samples}));
    best.degree(3);
    best.knots({0, 0, 0, 0, 0.25, 0.5, 0.75, 1, 1, 1, 1});
    best.control_points(values(48, 7 * 3));
    best.weights(values(49, 7));
    return best;
}

trajswarm_idl::CandidateBatch make_candidates(std::uint64_t batch_id, std::uint32_t candidates,
                                              std::uint32_t dimension) {
    trajswarm_idl::CandidateBatch batch;
    batch.request_id(kLateRequest);
    batch.problem_revision(2);
    batch.iteration(batch_id / 4);
    batch.batch_id(batch_id);
    batch.assigned_worker("");
    batch.dimension(dimension);
    batch.candidate_ids().resize(candidates);
    for (std::uint32_t i = 0; i < candidates; ++i)
        batch.candidate_ids()[i] = batch_id * 1000 + i;
    batch.values(values(1000 + batch_id, std::size_t{candidates} * dimension));
    // Values that lossy or text encodings would not keep: signed zero, a denormal, a NaN payload,
    // infinity.
    auto& v = batch.values();
    if (v.size() >= 4) {
        v[0] = -0.0;
        v[1] = std::numeric_limits<double>::denorm_min();
        v[2] = from_bits(0x7FF8000000012345ull);
        v[3] = -std::numeric_limits<double>::infinity();
    }
    return batch;
}

trajswarm_idl::EvaluationBatch evaluate(const trajswarm_idl::CandidateBatch& batch,
                                        const std::string& worker_id) {
    trajswarm_idl::EvaluationBatch out;
    out.request_id(batch.request_id());
    out.problem_revision(batch.problem_revision());
    out.iteration(batch.iteration());
    out.batch_id(batch.batch_id());
    out.worker_id(worker_id);
    out.candidate_ids(batch.candidate_ids());
    const std::size_t n = batch.candidate_ids().size();
    const std::size_t d = batch.dimension();
    for (std::size_t c = 0; c < n; ++c) {
        double squares = 0, sum = 0, absolute = 0, largest = -1e300, smallest = 1e300;
        std::uint32_t negatives = 0;
        for (std::size_t j = 0; j < d && c * d + j < batch.values().size(); ++j) {
            const double x = batch.values()[c * d + j];
            if (!std::isfinite(x))
                continue;
            squares += x * x;
            sum += x;
            absolute += std::abs(x);
            largest = std::max(largest, x);
            smallest = std::min(smallest, x);
            negatives += x < 0 ? 1 : 0;
        }
        trajswarm_idl::CostBreakdown cost;
        cost.total(squares);
        cost.execution_time(sum);
        cost.joint_distance(absolute);
        cost.cartesian_length(largest);
        cost.singularity(smallest);
        cost.obstacle(largest - smallest);
        cost.unreachable_samples(negatives);
        cost.joint_limit_samples(static_cast<std::uint32_t>(c));
        cost.colliding_samples(static_cast<std::uint32_t>(d - negatives));
        cost.uncertified_segments(static_cast<std::uint32_t>(c % 3));
        cost.penalty(squares > 100 ? 1e6 : 0.0);
        cost.min_clearance(c % 2 == 0 ? std::numeric_limits<double>::infinity() : sum / 3);
        cost.min_manipulability(absolute / static_cast<double>(d ? d : 1));
        cost.feasible(squares < 200);
        out.costs().push_back(cost);
    }
    out.evaluation_seconds(1e-3 * static_cast<double>(batch.batch_id()));
    return out;
}

std::vector<std::string> differences(const trajswarm_idl::Problem& a,
                                     const trajswarm_idl::Problem& b) {
    std::vector<std::string> d;
    compare(d, "request_id", a.request_id() == b.request_id());
    compare(d, "revision", a.revision() == b.revision());
    compare(d, "scenario_yaml", a.scenario_yaml() == b.scenario_yaml());
    compare(d, "robot_urdf", a.robot_urdf() == b.robot_urdf());
    compare(d, "acceleration_limits", same_bits(a.acceleration_limits(), b.acceleration_limits()));
    compare(d, "dimension", a.dimension() == b.dimension());
    compare(d, "torque_limits", same_bits(a.torque_limits(), b.torque_limits()));
    return d;
}

std::vector<std::string> differences(const trajswarm_idl::BestTrajectory& a,
                                     const trajswarm_idl::BestTrajectory& b) {
    std::vector<std::string> d;
    compare(d, "request_id", a.request_id() == b.request_id());
    compare(d, "iteration", a.iteration() == b.iteration());
    compare(d, "evaluations", a.evaluations() == b.evaluations());
    compare(d, "cost", same_bits(a.cost(), b.cost()));
    compare(d, "breakdown", same(a.breakdown(), b.breakdown()));
    compare(d, "decision", same_bits(a.decision(), b.decision()));
    compare(d, "times", same_bits(a.times(), b.times()));
    compare(d, "joints", same_bits(a.joints(), b.joints()));
    compare(d, "positions", same_bits(a.positions(), b.positions()));
    compare(d, "quaternions", same_bits(a.quaternions(), b.quaternions()));
    compare(d, "degree", a.degree() == b.degree());
    compare(d, "knots", same_bits(a.knots(), b.knots()));
    compare(d, "control_points", same_bits(a.control_points(), b.control_points()));
    compare(d, "weights", same_bits(a.weights(), b.weights()));
    return d;
}

std::vector<std::string> differences(const trajswarm_idl::CandidateBatch& a,
                                     const trajswarm_idl::CandidateBatch& b) {
    std::vector<std::string> d;
    compare(d, "request_id", a.request_id() == b.request_id());
    compare(d, "problem_revision", a.problem_revision() == b.problem_revision());
    compare(d, "iteration", a.iteration() == b.iteration());
    compare(d, "batch_id", a.batch_id() == b.batch_id());
    compare(d, "assigned_worker", a.assigned_worker() == b.assigned_worker());
    compare(d, "candidate_ids", a.candidate_ids() == b.candidate_ids());
    compare(d, "dimension", a.dimension() == b.dimension());
    compare(d, "values", same_bits(a.values(), b.values()));
    return d;
}

std::vector<std::string> differences(const trajswarm_idl::EvaluationBatch& a,
                                     const trajswarm_idl::EvaluationBatch& b) {
    std::vector<std::string> d;
    compare(d, "request_id", a.request_id() == b.request_id());
    compare(d, "problem_revision", a.problem_revision() == b.problem_revision());
    compare(d, "iteration", a.iteration() == b.iteration());
    compare(d, "batch_id", a.batch_id() == b.batch_id());
    compare(d, "worker_id", a.worker_id() == b.worker_id());
    compare(d, "candidate_ids", a.candidate_ids() == b.candidate_ids());
    bool costs_equal = a.costs().size() == b.costs().size();
    for (std::size_t i = 0; costs_equal && i < a.costs().size(); ++i)
        costs_equal = same(a.costs()[i], b.costs()[i]);
    compare(d, "costs", costs_equal);
    compare(d, "evaluation_seconds", same_bits(a.evaluation_seconds(), b.evaluation_seconds()));
    return d;
}

ExchangeResult run_coordinator(const ExchangeOptions& options) {
    ExchangeResult result;
    auto fail = [&](const std::string& message) { result.errors.push_back(message); };
    try {
        auto participant = make_participant(options.settings, "test_coordinator");
        // Late-joiner samples: the worker process does not exist yet when these are written.
        Writer<trajswarm_idl::Problem> problems(participant);
        problems.write(make_problem(kLateRequest, 1, options.dimension));
        problems.write(make_problem(kLateRequest, 2, options.dimension));
        problems.write(make_problem(kOtherRequest, 7, options.dimension));
        Writer<trajswarm_idl::BestTrajectory> best(participant);
        best.write(make_best_trajectory(kLateRequest, kBestTrajectorySamples));

        Reader<trajswarm_idl::WorkerStatus> statuses(participant);
        Writer<trajswarm_idl::CandidateBatch> candidates(participant);
        Reader<trajswarm_idl::EvaluationBatch> evaluations(participant);

        const int total = options.ping_pong_batches + options.burst_batches;
        ChildProcess worker(
            {options.peer_path, "worker", "--domain", std::to_string(options.settings.domain),
             "--profile", options.settings.profile_path, "--participant-profile",
             options.settings.participant_profile, "--batches", std::to_string(total),
             "--candidates", std::to_string(options.candidates), "--dimension",
             std::to_string(options.dimension)});
        if (!worker.running()) {
            fail("could not start " + options.peer_path);
            return result;
        }

        const auto ready_deadline = Clock::now() + milliseconds(20000);
        bool ready = false;
        while (!ready) {
            auto status = statuses.take(remaining(ready_deadline));
            if (!status)
                break;
            ready = status->state() == "ready";
        }
        if (!ready || !candidates.wait_for_readers(1, remaining(ready_deadline)) ||
            !evaluations.wait_for_writers(1, remaining(ready_deadline))) {
            fail("worker not ready within 20 s (exit code " +
                 std::to_string(worker.wait(milliseconds(0)).value_or(-1)) + ")");
            return result;
        }

        for (int i = 0; i < options.ping_pong_batches; ++i) {
            const auto batch = make_candidates(static_cast<std::uint64_t>(i), options.candidates,
                                               options.dimension);
            const auto start = Clock::now();
            candidates.write(batch);
            const auto evaluation = evaluations.take(milliseconds(5000));
            const auto stop = Clock::now();
            if (!evaluation) {
                fail("batch " + std::to_string(i) + ": no evaluation within 5 s");
                return result;
            }
            result.round_trip_us.push_back(
                std::chrono::duration<double, std::micro>(stop - start).count());
            const auto diffs = differences(evaluate(batch, evaluation->worker_id()), *evaluation);
            if (!diffs.empty())
                fail("batch " + std::to_string(i) + " differs in " + join(diffs));
        }

        std::map<std::uint64_t, trajswarm_idl::CandidateBatch> sent;
        const auto burst_start = Clock::now();
        for (int i = options.ping_pong_batches; i < total; ++i) {
            auto batch = make_candidates(static_cast<std::uint64_t>(i), options.candidates,
                                         options.dimension);
            candidates.write(batch);
            sent.emplace(batch.batch_id(), std::move(batch));
        }
        for (int received = 0; received < options.burst_batches; ++received) {
            const auto evaluation = evaluations.take(milliseconds(10000));
            if (!evaluation) {
                fail("burst: only " + std::to_string(received) + " of " +
                     std::to_string(options.burst_batches) + " evaluations within 10 s");
                return result;
            }
            const auto it = sent.find(evaluation->batch_id());
            if (it == sent.end()) {
                fail("burst: unexpected or duplicate batch " +
                     std::to_string(evaluation->batch_id()));
                continue;
            }
            const auto diffs =
                differences(evaluate(it->second, evaluation->worker_id()), *evaluation);
            if (!diffs.empty()) {
                fail("burst batch " + std::to_string(it->first) + " differs in " + join(diffs));
            }
            sent.erase(it);
        }
        result.burst_seconds = std::chrono::duration<double>(Clock::now() - burst_start).count();

        const auto code = worker.wait(milliseconds(20000));
        result.worker_exit_code = code.value_or(-1);
        if (!code)
            fail("worker did not exit within 20 s");
        else if (*code != 0)
            fail("worker exited with code " + std::to_string(*code));

        const SocketAudit audit = audit_own_sockets();
        result.loopback_sockets = audit.loopback_sockets;
        for (const auto& socket : audit.other_sockets)
            fail("non-loopback socket: " + socket);
    } catch (const std::exception& error) {
        fail(std::string("exception: ") + error.what());
    }
    return result;
}

int run_worker(const DdsSettings& settings, int expected_batches, std::uint32_t candidates,
               std::uint32_t dimension) {
    int failures = 0;
    auto fail = [&](const std::string& message) {
        std::cerr << "worker: " << message << "\n";
        ++failures;
    };
    try {
        auto participant = make_participant(settings, "test_worker");
        const std::string worker_id = "worker-" + std::to_string(getpid());

        // Late joiner: the coordinator wrote these before this process started. KEEP_LAST 1 per
        // instance: only revision 2 of kLateRequest may arrive, never revision 1.
        Reader<trajswarm_idl::Problem> problems(participant);
        Reader<trajswarm_idl::BestTrajectory> best(participant);
        std::map<std::string, trajswarm_idl::Problem> latest;
        const auto deadline = Clock::now() + milliseconds(10000);
        while (latest.size() < 2) {
            auto problem = problems.take(remaining(deadline));
            if (!problem)
                break;
            if (latest.count(problem->request_id()) != 0) {
                fail("second Problem for " + problem->request_id() + " (revision " +
                     std::to_string(problem->revision()) + ")");
            }
            latest[problem->request_id()] = *problem;
        }
        std::this_thread::sleep_for(milliseconds(200));
        for (const auto& extra : problems.take_all()) {
            fail("extra Problem " + extra.request_id() + " revision " +
                 std::to_string(extra.revision()));
        }
        const std::pair<const char*, std::uint64_t> expected_problems[] = {{kLateRequest, 2},
                                                                           {kOtherRequest, 7}};
        for (const auto& [request_id, revision] : expected_problems) {
            const auto it = latest.find(request_id);
            if (it == latest.end()) {
                fail(std::string("no Problem for ") + request_id + " within 10 s");
                continue;
            }
            const auto diffs =
                differences(make_problem(request_id, revision, dimension), it->second);
            if (!diffs.empty())
                fail(std::string("Problem ") + request_id + " differs in " + join(diffs));
        }
        const auto trajectory = best.take(milliseconds(10000));
        if (!trajectory) {
            fail("no BestTrajectory within 10 s");
        } else {
            const auto diffs = differences(
                make_best_trajectory(kLateRequest, kBestTrajectorySamples), *trajectory);
            if (!diffs.empty())
                fail("BestTrajectory differs in " + join(diffs));
        }

        Reader<trajswarm_idl::CandidateBatch> batches(participant);
        Writer<trajswarm_idl::EvaluationBatch> evaluations(participant);
        Writer<trajswarm_idl::WorkerStatus> status(participant);
        if (!batches.wait_for_writers(1, milliseconds(10000)) ||
            !evaluations.wait_for_readers(1, milliseconds(10000))) {
            fail("coordinator endpoints not matched within 10 s");
            return 4;
        }
        trajswarm_idl::WorkerStatus ready;
        ready.worker_id(worker_id);
        ready.threads(1);
        ready.state("ready");
        status.write(ready);

        for (int processed = 0; processed < expected_batches; ++processed) {
            const auto batch = batches.take(milliseconds(10000));
            if (!batch) {
                fail("only " + std::to_string(processed) + " of " +
                     std::to_string(expected_batches) + " batches within 10 s");
                return 4;
            }
            const auto diffs =
                differences(make_candidates(batch->batch_id(), candidates, dimension), *batch);
            if (!diffs.empty()) {
                fail("batch " + std::to_string(batch->batch_id()) + " differs in " + join(diffs));
            }
            evaluations.write(evaluate(*batch, worker_id));
        }
        if (!evaluations.wait_for_acknowledgments(milliseconds(10000))) {
            fail("evaluations not acknowledged within 10 s");
        }

        const SocketAudit audit = audit_own_sockets();
        for (const auto& socket : audit.other_sockets)
            fail("non-loopback socket: " + socket);
        if (audit.loopback_sockets == 0)
            fail("socket audit found no loopback socket at all");
    } catch (const std::exception& error) {
        std::cerr << "worker: exception: " << error.what() << "\n";
        return 5;
    }
    return failures == 0 ? 0 : 2;
}

}  // namespace trajswarm::dds::test
