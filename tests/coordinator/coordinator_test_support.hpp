#pragma once
// Pieces of the multi-process coordinator tests: started `trajswarm` processes with their output
// in files, a scratch directory, command lines of the subcommands, and readers of what the
// processes write (result files, JSON lines).
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace trajswarm::coordinator::test {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// A child process (fork + exec; descriptors >= 3 closed in the child, since Fast DDS sockets
// are inherited otherwise) with stdout and stderr in `<log_prefix>.out` / `.err`. Killed with
// SIGKILL and reaped on destruction unless it already exited.
class Process {
  public:
    Process(const std::vector<std::string>& argv, const std::string& log_prefix);
    ~Process();
    Process(const Process&) = delete;
    Process& operator=(const Process&) = delete;

    pid_t pid() const { return pid_; }
    bool running() const { return pid_ > 0; }
    void send_signal(int signal_number) const;
    // Exit code (128 + signal if killed), or nullopt if still running after `timeout`.
    std::optional<int> wait(milliseconds timeout);
    // SIGKILL and reap.
    void kill_now();

    std::string out() const;  // what it wrote to stdout so far
    std::string err() const;
    const std::string& name() const { return log_prefix_; }

  private:
    pid_t pid_ = -1;
    std::string log_prefix_;
};

// A fresh directory under /tmp, removed (with its content) on destruction.
class ScratchDirectory {
  public:
    explicit ScratchDirectory(const std::string& label);
    ~ScratchDirectory();
    const std::string& path() const { return path_; }
    std::string operator/(const std::string& name) const { return path_ + "/" + name; }

  private:
    std::string path_;
};

// Removes the shared-memory segments killed processes leave (`fastdds shm clean`), and with
// `domains` also the port segments of those domains that no process maps any more
// (deploy/dds/clean_shm.sh).
void clean_shared_memory(const std::set<int>& domains = {});

// The files of `domain`'s shared-memory ports in /dev/shm (`fastrtps_port<N>`, its lock and
// mutex), N from 7400 + 250 * domain.
std::vector<std::string> shared_memory_files(int domain);

std::string scenario_path(const std::string& name);  // deploy/scenarios/<name>.yaml

struct PlanArguments {
    std::string scenario = "two_obstacles";
    std::string algorithm = "ga";
    std::uint64_t seed = 1;
    std::uint64_t max_evaluations = 3000;
    std::vector<std::string> parameters;  // NAME=VALUE
    std::string out;
    std::string request_id;  // distributed only; empty: the client picks one
};

std::vector<std::string> coordinator_command(int domain, const std::string& state_dir);
std::vector<std::string> worker_command(int domain, int threads, const std::string& name);
std::vector<std::string> distributed_plan_command(int domain, const PlanArguments& plan);
std::vector<std::string> in_process_plan_command(const PlanArguments& plan);
std::vector<std::string> watch_command(int domain, const std::string& request_id);
std::vector<std::string> cancel_command(int domain, const std::string& request_id);

std::string read_file(const std::string& path);
nlohmann::json read_json(const std::string& path);
// Every complete line of `text` parsed as JSON (unparsable lines skipped).
std::vector<nlohmann::json> json_lines(const std::string& text);

// Polls `condition` every `period` until it holds (true) or `timeout` passes (false).
bool wait_until(const std::function<bool()>& condition, milliseconds timeout,
                milliseconds period = milliseconds(50));

// result.json without what legitimately differs between two runs (timings, threads).
nlohmann::json comparable_result(const std::string& out_directory);

// Last `lines` lines of text, for failure messages.
std::string tail(const std::string& text, std::size_t lines = 25);

}  // namespace trajswarm::coordinator::test
