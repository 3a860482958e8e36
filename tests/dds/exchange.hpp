#pragma once
// A coordinator/worker exchange between two processes, used by the round-trip and loopback tests:
// late-joining Problem and BestTrajectory (TRANSIENT_LOCAL), then CandidateBatch ->
// EvaluationBatch ping-pong and a burst. Every value is deterministic, so each side checks what
// it receives against what it computes itself.
#include <cstdint>
#include <string>
#include <vector>

#include <trajswarm_idl/trajswarm.h>

#include "trajswarm/dds/settings.hpp"

namespace trajswarm::dds::test {

struct ExchangeOptions {
    DdsSettings settings;
    std::string peer_path;  // the dds_peer executable (started as the worker)
    int ping_pong_batches = 40;
    int burst_batches = 24;
    std::uint32_t candidates = 64;
    std::uint32_t dimension = 40;
};

struct ExchangeResult {
    std::vector<std::string> errors;    // empty on success
    std::vector<double> round_trip_us;  // one per ping-pong batch
    double burst_seconds = 0;           // write all burst batches -> last evaluation back
    int worker_exit_code = -1;
    int loopback_sockets = 0;  // of the coordinator process
};

// The coordinator side; starts the worker (peer_path worker ...) after publishing the
// late-joiner samples, and waits for it to exit.
ExchangeResult run_coordinator(const ExchangeOptions& options);

// The worker side; returns the process exit code (0 = everything arrived intact).
int run_worker(const DdsSettings& settings, int expected_batches, std::uint32_t candidates,
               std::uint32_t dimension);

// Deterministic content shared by both sides.
trajswarm_idl::Problem make_problem(const std::string& request_id, std::uint64_t revision,
                                    std::uint32_t dimension);
trajswarm_idl::BestTrajectory make_best_trajectory(const std::string& request_id,
                                                   std::uint32_t samples);
trajswarm_idl::CandidateBatch make_candidates(std::uint64_t batch_id, std::uint32_t candidates,
                                              std::uint32_t dimension);
trajswarm_idl::EvaluationBatch evaluate(const trajswarm_idl::CandidateBatch& batch,
                                        const std::string& worker_id);

// Bitwise equality of every field (so -0.0, NaN payloads and denormals must survive); returns the
// names of differing fields.
std::vector<std::string> differences(const trajswarm_idl::Problem& a,
                                     const trajswarm_idl::Problem& b);
std::vector<std::string> differences(const trajswarm_idl::BestTrajectory& a,
                                     const trajswarm_idl::BestTrajectory& b);
std::vector<std::string> differences(const trajswarm_idl::CandidateBatch& a,
                                     const trajswarm_idl::CandidateBatch& b);
std::vector<std::string> differences(const trajswarm_idl::EvaluationBatch& a,
                                     const trajswarm_idl::EvaluationBatch& b);

constexpr char kLateRequest[] = "req-late-a";           // published at revisions 1 then 2
constexpr char kOtherRequest[] = "req-late-b";          // published at revision 7
constexpr std::uint32_t kBestTrajectorySamples = 2000;  // ~225 KB: fragmented over UDP

}  // namespace trajswarm::dds::test
