#include "worker_command.hpp"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "cpu_affinity.hpp"
#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/settings.hpp"
#include "trajswarm/core/error.hpp"
#include "workers/evaluation_pool.hpp"
#include "workers/worker.hpp"

namespace trajswarm::cli {
namespace {

struct WorkerCommandOptions {
    int threads = 0;
    long idle_spin_us = 1000;
    int domain = 0;
    std::string profile;
    std::string name;
    std::string cpus;
    bool cpus_given = false;
};

sigset_t stop_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    return set;
}

// SIGINT/SIGTERM are blocked in every thread (Fast DDS's included, which inherit the mask) and
// taken by one thread with sigwait(): it may then call request_stop(), which a signal handler
// could not. A second signal during the shutdown exits at once.
class StopSignalThread {
  public:
    explicit StopSignalThread(worker::Worker& worker)
        : thread_([this, &worker] {
              const sigset_t set = stop_signals();
              bool stopping = false;
              while (true) {
                  int signal_number = 0;
                  if (sigwait(&set, &signal_number) != 0)
                      continue;
                  if (finished_.load())
                      return;
                  if (stopping) {
                      spdlog::warn("second {}: exiting now", strsignal(signal_number));
                      std::_Exit(1);
                  }
                  spdlog::info("{}: stopping", strsignal(signal_number));
                  stopping = true;
                  worker.request_stop();
              }
          }) {}

    ~StopSignalThread() {
        finished_ = true;
        pthread_kill(thread_.native_handle(), SIGTERM);
        thread_.join();
    }

    StopSignalThread(const StopSignalThread&) = delete;
    StopSignalThread& operator=(const StopSignalThread&) = delete;

  private:
    std::atomic<bool> finished_{false};
    std::thread thread_;
};

int run_worker(const WorkerCommandOptions& o) {
    if (o.threads < 0)
        throw UsageError(
            "--threads must be at least 1 (or 0 for one per CPU the worker may run on)");
    const long max_spin = static_cast<long>(worker::EvaluationPool::kMaxIdleSpin.count());
    if (o.idle_spin_us < 0 || o.idle_spin_us > max_spin) {
        throw UsageError("--idle-spin-us must be in [0, " + std::to_string(max_spin) +
                         "] (0: evaluation threads sleep as soon as they run out of work)");
    }
    if (o.domain < 0 || o.domain > dds::kMaxDomainId) {
        throw UsageError("--domain must be in [0, " + std::to_string(dds::kMaxDomainId) + "]");
    }
    const std::vector<int> cpus =
        o.cpus_given ? parse_cpu_list(o.cpus, "--cpus") : std::vector<int>{};
    worker::WorkerOptions options;
    options.threads = static_cast<std::size_t>(o.threads);
    options.idle_spin = std::chrono::microseconds(o.idle_spin_us);
    options.dds.domain = o.domain;
    if (!o.profile.empty())
        options.dds.profile_path = o.profile;
    options.worker_id = o.name;

    if (o.cpus_given) {
        pin_process_to_cpus(cpus, "--cpus");  // before DDS and the pool start their threads
        spdlog::info("worker: restricted to CPUs {}", format_cpu_list(cpus));
    }
    // Before any thread exists, so that every thread inherits the mask.
    const sigset_t set = stop_signals();
    if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0)
        throw Error("worker: cannot block SIGINT/SIGTERM");
    std::unique_ptr<worker::Worker> worker;
    try {
        worker = std::make_unique<worker::Worker>(options);
    } catch (const dds::DdsError& e) {
        throw Error(std::string("worker: DDS setup failed: ") + e.what());
    }
    {
        StopSignalThread signals(*worker);
        worker->run();
    }
    worker.reset();
    return 0;
}

}  // namespace

void add_worker_command(CLI::App& app, std::function<int()>& action) {
    auto options = std::make_shared<WorkerCommandOptions>();
    CLI::App* sub = app.add_subcommand(
        "worker", "evaluate candidate batches for the distributed planner (until SIGINT/SIGTERM)");
    sub->add_option(
        "--threads", options->threads,
        "evaluation threads (default 0: one per CPU the worker may run on, see --cpus)");
    sub->add_option("--idle-spin-us", options->idle_spin_us,
                    "how long an evaluation thread that finished its work polls for the next "
                    "batch before it sleeps, yielding its core to other threads meanwhile "
                    "(default 1000; 0: sleep at once)");
    sub->add_option("--domain", options->domain, "DDS domain id (default 0)");
    sub->add_option("--profile", options->profile,
                    "Fast DDS XML profile (default $TRAJSWARM_DDS_PROFILE or "
                    "deploy/dds/loopback.xml)");
    sub->add_option("--name", options->name, "worker id (default <hostname>-<pid>)");
    CLI::Option* cpus =
        sub->add_option("--cpus", options->cpus,
                        "run the whole worker, DDS threads included, on these CPUs only, like "
                        "taskset -c (e.g. 0, 0,2 or 0-3; default: wherever the kernel places it)");
    sub->callback([options, cpus, &action] {
        options->cpus_given = cpus->count() > 0;
        action = [options] { return run_worker(*options); };
    });
}

}  // namespace trajswarm::cli
