#pragma once
// Pieces shared by the worker tests: the started `trajswarm worker` processes, a minimal
// coordinator's samples (Problem, CandidateBatch), the in-process reference evaluation, and
// collectors for what the workers publish.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <trajswarm_idl/trajswarm.h>

#include "child_process.hpp"
#include "trajswarm/core/random.hpp"
#include "trajswarm/dds/keyed_reader.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"
#include "trajswarm/problem/scenario.hpp"
#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::worker::test {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

using dds::test::ChildProcess;
using dds::test::clean_shared_memory;

// `trajswarm worker --threads T --domain D --name NAME`.
std::vector<std::string> worker_command(int domain, int threads, const std::string& name);

// The scenario file's sources and its built cost model (the in-process reference).
struct ReferenceProblem {
    explicit ReferenceProblem(const std::string& scenario_path);
    ScenarioSources sources;
    Scenario scenario;
    CostModel model;
};

trajswarm_idl::Problem make_problem(const std::string& request_id, std::uint64_t revision,
                                    const ReferenceProblem& reference);

// Uniform in the path model's bounds; the first candidate is the initial guess if `with_guess`.
std::vector<std::vector<double>> random_candidates(const CostModel& model, Random& random,
                                                   std::size_t count, bool with_guess);

trajswarm_idl::CandidateBatch make_batch(const std::string& request_id, std::uint64_t revision,
                                         std::uint64_t batch_id, const std::string& assigned,
                                         const std::vector<std::vector<double>>& candidates,
                                         std::uint64_t first_candidate_id);

// Every field of `got` against `sent` and an in-process evaluate() of each candidate, bit for
// bit (memcmp); returns what differs (empty: identical).
std::vector<std::string> check_evaluation(const trajswarm_idl::EvaluationBatch& got,
                                          const trajswarm_idl::CandidateBatch& sent,
                                          const CostModel& model,
                                          const std::string& expected_worker);

// Every EvaluationBatch received, by (request_id, batch_id), in arrival order.
class EvaluationCollector {
  public:
    explicit EvaluationCollector(dds::ParticipantHandle participant);
    // Takes samples until every (request, batch) of `expected` arrived or `timeout` passed.
    void collect_until(const std::set<std::pair<std::string, std::uint64_t>>& expected,
                       milliseconds timeout);
    void collect_for(milliseconds duration);
    const std::vector<trajswarm_idl::EvaluationBatch>& received() const { return received_; }
    std::vector<const trajswarm_idl::EvaluationBatch*> answers(const std::string& request_id,
                                                               std::uint64_t batch_id) const;
    dds::Reader<trajswarm_idl::EvaluationBatch>& reader() { return reader_; }

  private:
    dds::Reader<trajswarm_idl::EvaluationBatch> reader_;
    std::vector<trajswarm_idl::EvaluationBatch> received_;
};

// Every WorkerStatus event (samples, disposals), per worker id, from Fast DDS's listener thread.
class StatusLog {
  public:
    explicit StatusLog(dds::ParticipantHandle participant);
    std::vector<trajswarm_idl::WorkerStatus> samples(const std::string& worker_id) const;
    bool disposed(const std::string& worker_id) const;
    // True once a sample of `worker_id` satisfying `predicate` arrived.
    template <typename Predicate>
    bool wait_for(const std::string& worker_id, milliseconds timeout, Predicate predicate) const {
        const auto deadline = Clock::now() + timeout;
        while (Clock::now() < deadline) {
            for (const auto& sample : samples(worker_id))
                if (predicate(sample))
                    return true;
            std::this_thread::sleep_for(milliseconds(20));
        }
        return false;
    }

  private:
    void on_event(dds::InstanceEvent<trajswarm_idl::WorkerStatus>&& event);
    mutable std::mutex mutex_;
    std::map<std::string, std::vector<trajswarm_idl::WorkerStatus>> samples_;
    std::set<std::string> disposed_;
    dds::KeyedReader<trajswarm_idl::WorkerStatus> reader_;
};

// The coordinator's side of a worker test on `domain`: Problems and batches out, answers and
// heartbeats in.
struct TestCoordinator {
    explicit TestCoordinator(int domain);
    dds::ParticipantHandle participant;
    dds::Writer<trajswarm_idl::Problem> problems;
    dds::Writer<trajswarm_idl::CandidateBatch> batches;
    EvaluationCollector evaluations;
    StatusLog statuses;
};

}  // namespace trajswarm::worker::test
