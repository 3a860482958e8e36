// Measures the evaluations/s of one `trajswarm worker` process, as a coordinator sees it.
//   worker_throughput [--threads N] [--domain D] [--batches B] [--candidates C]
//                     [--scenario FILE] [--in-flight K]
// Starts the worker, publishes the scenario's Problem, keeps K batches of C random in-bounds
// candidates in flight (default 2 x threads) until B batches are answered, and prints the
// throughput next to an in-process single-thread reference and the worker's own heartbeat figure.
// Defaults: 1 thread, domain 219, 200 batches of 32 candidates, two_obstacles.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <string>

#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/writer.hpp"
#include "worker_test_support.hpp"

using namespace trajswarm::worker::test;
using trajswarm::CostWorkspace;
using trajswarm::Random;

int main(int argc, char** argv) {
    std::map<std::string, std::string> options = {
        {"threads", "1"},
        {"domain", "219"},
        {"batches", "200"},
        {"candidates", "32"},
        {"in-flight", "0"},
        {"scenario", std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/two_obstacles.yaml"}};
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string name = argv[i];
        if (name.rfind("--", 0) != 0 || !options.count(name.substr(2))) {
            std::fprintf(stderr, "worker_throughput: unknown option %s\n", argv[i]);
            return 64;
        }
        options[name.substr(2)] = argv[i + 1];
    }
    const int threads = std::stoi(options["threads"]);
    const int domain = std::stoi(options["domain"]);
    const std::size_t total_batches = std::stoul(options["batches"]);
    const std::size_t candidates = std::stoul(options["candidates"]);
    std::size_t in_flight = std::stoul(options["in-flight"]);
    if (in_flight == 0)
        in_flight = 2 * static_cast<std::size_t>(threads);

    const ReferenceProblem reference(options["scenario"]);
    Random random(5);
    // Prepared up front so that the coordinator side spends no time on them while measuring.
    std::vector<trajswarm_idl::CandidateBatch> batches;
    for (std::size_t b = 0; b < total_batches; ++b) {
        batches.push_back(make_batch("bench", 1, b, "",
                                     random_candidates(reference.model, random, candidates, false),
                                     b * candidates));
    }

    // In-process reference: one thread, the same candidates.
    double in_process_per_second = 0;
    {
        CostWorkspace workspace(reference.model);
        const auto start = Clock::now();
        std::size_t evaluated = 0;
        for (std::size_t b = 0; b < std::min<std::size_t>(total_batches, 50); ++b) {
            const auto& values = batches[b].values();
            for (std::size_t i = 0; i < candidates; ++i, ++evaluated)
                trajswarm::evaluate(reference.model, values.data() + i * batches[b].dimension(),
                                    workspace);
        }
        in_process_per_second =
            evaluated / std::chrono::duration<double>(Clock::now() - start).count();
    }

    trajswarm::dds::DdsSettings settings;
    settings.domain = domain;
    auto participant = trajswarm::dds::make_participant(settings, "throughput coordinator");
    trajswarm::dds::Writer<trajswarm_idl::Problem> problems(participant);
    trajswarm::dds::Writer<trajswarm_idl::CandidateBatch> writer(participant);
    EvaluationCollector results(participant);
    StatusLog statuses(participant);
    problems.write(make_problem("bench", 1, reference));

    int exit_code = 0;
    {
        ChildProcess worker(worker_command(domain, threads, "throughput-worker"));
        if (!statuses.wait_for("throughput-worker", std::chrono::seconds(20),
                               [](const auto&) { return true; }) ||
            !writer.wait_for_readers(1, std::chrono::seconds(20)) ||
            !results.reader().wait_for_writers(1, std::chrono::seconds(20))) {
            std::fprintf(stderr, "worker did not come up\n");
            return 1;
        }
        // Warm-up: the first batch also waits for the Problem to be built.
        writer.write(batches[0]);
        results.collect_until({{"bench", 0}}, std::chrono::seconds(20));

        std::size_t sent = 1, answered = 0;
        const auto start = Clock::now();
        while (sent < total_batches && sent - 1 - answered < in_flight)
            writer.write(batches[sent++]);
        while (answered + 1 < total_batches) {
            auto evaluation = results.reader().take(std::chrono::seconds(10));
            if (!evaluation) {
                std::fprintf(stderr, "timed out after %zu answers\n", answered);
                exit_code = 1;
                break;
            }
            ++answered;
            if (sent < total_batches)
                writer.write(batches[sent++]);
        }
        const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
        const double per_second = static_cast<double>(answered * candidates) / seconds;
        std::this_thread::sleep_for(std::chrono::milliseconds(600));
        const auto heartbeats = statuses.samples("throughput-worker");
        std::printf(
            "worker --threads %d: %zu batches x %zu candidates, %zu in flight: %.0f "
            "evaluations/s (%.2f s); heartbeat capacity %.0f/s; in-process 1 thread %.0f/s\n",
            threads, answered, candidates, in_flight, per_second, seconds,
            heartbeats.empty() ? 0.0 : heartbeats.back().evaluations_per_second(),
            in_process_per_second);
        worker.send_signal(SIGTERM);
        const auto code = worker.wait(std::chrono::seconds(20));
        if (!code || *code != 0)
            exit_code = 1;
    }
    clean_shared_memory();
    return exit_code;
}
