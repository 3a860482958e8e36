#include "coordinator_command.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "cli_common.hpp"
#include "coordinator/checkpoint.hpp"
#include "coordinator/coordinator.hpp"
#include "coordinator_spotter.hpp"
#include "cpu_affinity.hpp"
#include "plan_client.hpp"
#include "support/shutdown_signal.hpp"

namespace trajswarm::cli {
namespace {

// How long a starting coordinator listens for another one before it serves (discovery of a
// live participant on the loopback profile takes well under a second; with DDS Security the
// authentication handshake comes on top).
constexpr std::chrono::milliseconds kOtherCoordinatorWait{1500};
constexpr std::chrono::milliseconds kOtherSecureCoordinatorWait{3000};

struct CoordinatorArguments {
    DdsOptions dds;
    std::string state_dir;
    std::size_t max_population = 4096;
    std::size_t max_request_bytes = 1 << 20;
    std::size_t batch_size = 0;
    double progress_interval = 0.05;
    double best_interval = 0.25;
    double worker_timeout = 2.0;
    double no_worker_timeout = 0.0;
    double client_grace = 30.0;
    std::string keep_finished = "1d";
    std::string cpus;
    bool cpus_given = false;
};

int run_coordinator(const CoordinatorArguments& a) {
    if (a.batch_size > 1000000) {
        throw UsageError("--batch-size: at most 1000000 (0: automatic)");
    }
    if (!(a.progress_interval >= 0) || !std::isfinite(a.progress_interval)) {
        throw UsageError("--progress-interval: must be a finite number of seconds >= 0");
    }
    if (!(a.best_interval >= 0) || !std::isfinite(a.best_interval)) {
        throw UsageError("--best-interval: must be a finite number of seconds >= 0");
    }
    if (!(a.worker_timeout > 0)) {
        throw UsageError("--worker-timeout: must be positive");
    }
    if (!(a.client_grace >= 0) || !std::isfinite(a.client_grace)) {
        throw UsageError("--client-grace-seconds: must be a finite number >= 0");
    }
    if (!(a.no_worker_timeout >= 0)) {
        throw UsageError("--no-worker-timeout: must be >= 0");
    }
    const double keep_finished = parse_duration(a.keep_finished, "--keep-finished");
    if (a.cpus_given) {
        const std::vector<int> cpus = parse_cpu_list(a.cpus, "--cpus");
        pin_process_to_cpus(cpus, "--cpus");  // before DDS starts its threads
        spdlog::info("coordinator: restricted to CPUs {}", format_cpu_list(cpus));
    }
    coordinator::ShutdownSignal shutdown;  // before DDS starts its threads
    coordinator::CoordinatorConfig config;
    config.state_directory =
        a.state_dir.empty() ? coordinator::default_state_directory() : a.state_dir;
    config.limits.max_population = a.max_population;
    config.limits.max_request_bytes = a.max_request_bytes;
    config.scheduler.batch_size = a.batch_size;
    config.progress_interval_seconds = a.progress_interval;
    config.best_interval_seconds = a.best_interval;
    config.worker_timeout_seconds = a.worker_timeout;
    config.no_worker_timeout_seconds = a.no_worker_timeout;
    config.client_grace_seconds = a.client_grace;
    config.keep_finished_seconds = keep_finished;
    auto participant = make_cli_participant(a.dds, kCoordinatorParticipantName);
    // One coordinator per domain: two would both accept every request and the workers would do
    // the work twice. A second one refuses to start (exit 1) and says which one it saw.
    const bool secure = is_secure_participant(*participant);
    CoordinatorSpotter spotter(secure);
    participant->set_listener(&spotter, eprosima::fastdds::dds::StatusMask::none());
    struct Unlisten {
        eprosima::fastdds::dds::DomainParticipant& p;
        ~Unlisten() { p.set_listener(nullptr); }
    } unlisten{*participant};
    std::this_thread::sleep_for(secure ? kOtherSecureCoordinatorWait : kOtherCoordinatorWait);
    if (const auto others = spotter.others(); !others.empty()) {
        spdlog::error(
            "coordinator: another coordinator (participant {}) is serving DDS domain {}; "
            "refusing to start (one coordinator per domain)",
            others.front(), a.dds.domain);
        return 1;
    }
    spotter.serving();
    spdlog::info("coordinator: domain {}, state directory '{}'", a.dds.domain,
                 config.state_directory);
    coordinator::Coordinator service(config, participant);
    service.run(shutdown.flag());
    if (shutdown.signal_number() != 0) {
        spdlog::info("coordinator: signal {} received, stopped", shutdown.signal_number());
    }
    return 0;
}

}  // namespace

void add_coordinator_command(CLI::App& app, std::function<int()>& action) {
    auto a = std::make_shared<CoordinatorArguments>();
    CLI::App* sub = app.add_subcommand("coordinator", "serve plan requests over DDS");
    add_dds_options(*sub, a->dds);
    sub->add_option("--state-dir", a->state_dir,
                    "checkpoint directory (default: $XDG_STATE_HOME/trajswarm, else "
                    "~/.local/state/trajswarm, else ./trajswarm-state)");
    sub->add_option("--max-population", a->max_population,
                    "largest population / swarm / neighbour count accepted")
        ->capture_default_str();
    sub->add_option("--max-request-bytes", a->max_request_bytes,
                    "largest scenario YAML + URDF accepted")
        ->capture_default_str();
    sub->add_option("--batch-size", a->batch_size,
                    "candidates per batch sent to a worker (0: automatic, about one batch per "
                    "live worker thread, at most 64 candidates)")
        ->capture_default_str();
    sub->add_option("--progress-interval", a->progress_interval,
                    "while running, publish progress at most every this many seconds (0: after "
                    "every iteration; the last iteration's is always published)")
        ->capture_default_str();
    sub->add_option("--best-interval", a->best_interval,
                    "while running, publish an improved best trajectory at most every this many "
                    "seconds (0: every improvement; the final best is always published)")
        ->capture_default_str();
    sub->add_option("--worker-timeout", a->worker_timeout,
                    "seconds without heartbeat after which a worker is considered gone")
        ->capture_default_str();
    sub->add_option("--no-worker-timeout", a->no_worker_timeout,
                    "fail a request that waited this long for a worker (0: wait for ever)")
        ->capture_default_str();
    sub->add_option("--client-grace-seconds", a->client_grace,
                    "cancel a running request this long after its client is gone (its "
                    "participant's request writer left; a dead client is noticed after its DDS "
                    "lease, 10 s with the shipped profiles); 0: requests outlive their clients")
        ->capture_default_str();
    sub->add_option("--keep-finished", a->keep_finished,
                    "remove a finished request's checkpoint record from the state directory once "
                    "it is this old (a number with s, m, h or d; plain: seconds; 0: keep for "
                    "ever); until then a re-delivered request is answered, not run again")
        ->capture_default_str();
    CLI::Option* cpus =
        sub->add_option("--cpus", a->cpus,
                        "run the coordinator, DDS threads included, on these CPUs only, like "
                        "taskset -c (e.g. 1 or 0-3; default: wherever the kernel places it)");
    sub->callback([a, cpus, &action] {
        a->cpus_given = cpus->count() > 0;
        action = [a] { return run_coordinator(*a); };
    });
}

}  // namespace trajswarm::cli
