// Writes the generated seeds of the committed fuzz corpus (tests/fuzz/corpus/): checkpoints of
// small plan sessions of every algorithm (one mid-run, one finished) for the checkpoint target,
// and one serialised sample of each wire type for the wire target. The text seeds (scenario
// YAML, URDF) are copies of shipped files. Run by hand when a format changes:
//   build/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "coordinator/checkpoint.hpp"
#include "trajswarm/dds/topics.hpp"
#include "trajswarm/planning/plan_session.hpp"

namespace {

void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out)
        throw std::runtime_error("cannot write " + path);
}

// Checkpoint files as the fuzz target takes them: first byte 0 and the whole file, or first
// byte 1 and the body between version and checksum.
void checkpoint_seeds(const std::string& dir) {
    for (const std::string algorithm : {"ga", "pso", "sa", "cmaes"}) {
        trajswarm::PlanSessionSpec spec;
        spec.algorithm = algorithm;
        spec.seed = 3;
        spec.budget.max_evaluations = 64;
        spec.bounds.lower = {-1.0, -1.0};
        spec.bounds.upper = {1.0, 1.0};
        if (algorithm == "ga" || algorithm == "pso")
            spec.parameters[algorithm == "ga" ? "population" : "swarm_size"] = 6;
        trajswarm::PlanSession session(spec);
        // One iteration told, so that the snapshot holds a population with costs.
        const auto pending = session.pending();
        std::vector<std::uint64_t> ids;
        std::vector<trajswarm::CostBreakdown> results;
        for (const auto& c : pending) {
            ids.push_back(c.id);
            trajswarm::CostBreakdown b;
            b.total = c.x[0] * c.x[0] + c.x[1] * c.x[1];
            results.push_back(b);
        }
        session.tell(ids, results, 0.01);
        trajswarm::coordinator::Checkpoint checkpoint;
        checkpoint.sequence = 5;
        checkpoint.request.request_id = "seed-" + algorithm;
        checkpoint.request.client_id = "fuzz";
        checkpoint.request.scenario_yaml = "name: x\n";
        checkpoint.request.algorithm = algorithm;
        checkpoint.request.max_evaluations = 64;
        checkpoint.request.torque_limits = {970, 1630, 570, 110, 120, 10};
        checkpoint.session = session.serialize();
        std::vector<std::uint8_t> file = trajswarm::coordinator::encode_checkpoint(checkpoint);
        // The same as a body (first byte 1): magic, version and checksum made by the target.
        std::vector<std::uint8_t> body{1};
        body.insert(body.end(), file.begin() + 16, file.end() - 8);
        write_file(dir + "/body_" + algorithm, body);
        if (algorithm == "ga") {
            file.insert(file.begin(), 0);
            write_file(dir + "/running_ga", file);
            checkpoint.finished = true;
            checkpoint.final_state = 5;
            checkpoint.final_reason = "max_evaluations";
            checkpoint.session.clear();
            file = trajswarm::coordinator::encode_checkpoint(checkpoint);
            file.insert(file.begin(), 0);
            write_file(dir + "/finished_ga", file);
        }
    }
}

template <typename T>
void wire_seed(const std::string& dir, const std::string& name, std::uint8_t which, T sample) {
    typename trajswarm::dds::TopicTraits<T>::PubSubType type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(
        type.getSerializedSizeProvider(&sample)());
    if (!type.serialize(&sample, &payload))
        throw std::runtime_error("cannot serialise a " + name);
    std::vector<std::uint8_t> bytes{which};
    bytes.insert(bytes.end(), payload.data, payload.data + payload.length);
    write_file(dir + "/" + name, bytes);
}

// Request r-1's batch 4 of candidates 1 and 2, as both batch messages identify it (the bytes
// follow the IDL's field order, not the order of these calls).
template <typename Batch>
Batch batch_sample() {
    Batch batch;
    batch.request_id("r-1");
    batch.batch_id(4);
    batch.candidate_ids({1, 2});
    return batch;
}

void wire_seeds(const std::string& dir) {
    trajswarm_idl::PlanRequest request;
    request.request_id("r-1");
    request.client_id("c-1");
    request.scenario_yaml("name: x\n");
    request.robot_urdf("<robot name=\"r\"/>");
    request.acceleration_limits({1, 2, 3, 4, 5, 6});
    request.algorithm("ga");
    request.parameter_names({"population"});
    request.parameter_values({8});
    request.max_evaluations(100);
    request.torque_limits({970, 1630, 570, 110, 120, 10});
    wire_seed(dir, "plan_request", 0, request);
    trajswarm_idl::PlanStatus status;
    status.request_id("r-1");
    status.state(trajswarm_idl::SUCCEEDED);
    status.client_id("c-1");
    status.has_summary(true);
    status.summary().decision({0.5, 0.25});
    status.summary().history_best_cost({3.0, 2.0});
    status.summary().history_evaluations({8, 16});
    wire_seed(dir, "plan_status", 1, status);
    trajswarm_idl::Problem problem;
    problem.request_id("r-1");
    problem.revision(1);
    problem.scenario_yaml("name: x\n");
    problem.dimension(2);
    problem.torque_limits({970, 1630, 570, 110, 120, 10});
    wire_seed(dir, "problem", 2, problem);
    auto batch = batch_sample<trajswarm_idl::CandidateBatch>();
    batch.assigned_worker("w-1");
    batch.dimension(2);
    batch.values({0.1, 0.2, 0.3, 0.4});
    wire_seed(dir, "candidate_batch", 3, batch);
    auto answer = batch_sample<trajswarm_idl::EvaluationBatch>();
    answer.worker_id("w-1");
    std::vector<trajswarm_idl::CostBreakdown> costs(2);
    costs[0].total(1.5);
    costs[0].feasible(true);
    costs[1].total(2.5);
    costs[1].colliding_samples(3);
    answer.costs(costs);
    wire_seed(dir, "evaluation_batch", 4, answer);
    trajswarm_idl::Progress progress;
    progress.request_id("r-1");
    progress.iteration(3);
    wire_seed(dir, "progress", 5, progress);
    trajswarm_idl::BestTrajectory best;
    best.request_id("r-1");
    best.times({0.0, 0.1});
    best.joints(std::vector<double>(12, 0.5));
    best.degree(3);
    wire_seed(dir, "best_trajectory", 6, best);
    trajswarm_idl::CancelRequest cancel;
    cancel.request_id("r-1");
    cancel.client_id("c-1");
    wire_seed(dir, "cancel_request", 7, cancel);
    trajswarm_idl::WorkerStatus worker;
    worker.worker_id("w-1");
    worker.threads(2);
    worker.state("idle");
    worker.heartbeat_seq(9);
    wire_seed(dir, "worker_status", 8, worker);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s CORPUS_DIR (writes CORPUS_DIR/checkpoint, /wire)\n",
                     argv[0]);
        return 2;
    }
    try {
        checkpoint_seeds(std::string(argv[1]) + "/checkpoint");
        wire_seeds(std::string(argv[1]) + "/wire");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
        return 1;
    }
    return 0;
}
