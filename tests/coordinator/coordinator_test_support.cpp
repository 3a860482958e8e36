#include "coordinator_test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace trajswarm::coordinator::test {

Process::Process(const std::vector<std::string>& argv, const std::string& log_prefix)
    : log_prefix_(log_prefix) {
    const std::string out_path = log_prefix + ".out";
    const std::string err_path = log_prefix + ".err";
    std::vector<char*> args;
    for (const std::string& a : argv)
        args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_ = fork();
    if (pid_ < 0)
        throw std::runtime_error("fork failed");
    if (pid_ == 0) {
        const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int null = open("/dev/null", O_RDONLY);
        if (out < 0 || err < 0 || null < 0)
            _exit(126);
        dup2(null, 0);
        dup2(out, 1);
        dup2(err, 2);
        close_range(3, ~0U, 0);  // the test's own DDS sockets must not leak into the child
        // Signals blocked in the parent (none here) would be inherited; start clean.
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, nullptr);
        execv(args[0], args.data());
        _exit(127);
    }
}

Process::~Process() {
    kill_now();
}

void Process::send_signal(int signal_number) const {
    if (pid_ > 0)
        ::kill(pid_, signal_number);
}

std::optional<int> Process::wait(milliseconds timeout) {
    if (pid_ <= 0)
        return std::nullopt;
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        int status = 0;
        const pid_t done = waitpid(pid_, &status, WNOHANG);
        if (done == pid_) {
            pid_ = -1;
            if (WIFEXITED(status))
                return WEXITSTATUS(status);
            return 128 + WTERMSIG(status);
        }
        if (Clock::now() >= deadline)
            return std::nullopt;
        std::this_thread::sleep_for(milliseconds(20));
    }
}

void Process::kill_now() {
    if (pid_ > 0) {
        ::kill(pid_, SIGKILL);
        int status = 0;
        waitpid(pid_, &status, 0);
        pid_ = -1;
    }
}

std::string Process::out() const {
    return read_file(log_prefix_ + ".out");
}

std::string Process::err() const {
    return read_file(log_prefix_ + ".err");
}

ScratchDirectory::ScratchDirectory(const std::string& label) {
    path_ = (std::filesystem::temp_directory_path() /
             ("trajswarm_coord_" + label + "_" + std::to_string(getpid())))
                .string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
}

ScratchDirectory::~ScratchDirectory() {
    std::error_code ignored;
    if (std::getenv("TRAJSWARM_KEEP_TEST_FILES") == nullptr)
        std::filesystem::remove_all(path_, ignored);
}

void clean_shared_memory(const std::set<int>& domains) {
    std::string command = std::string(TRAJSWARM_DEPLOY_DIR) + "/dds/clean_shm.sh";
    if (domains.empty()) {
        command = "fastdds shm clean";
    }
    for (int domain : domains) {
        command += " " + std::to_string(domain);
    }
    if (std::system((command + " > /dev/null 2>&1").c_str()) != 0) {
        // Nothing to clean, or the tool is missing: the caller checks what is left if it cares.
    }
}

std::vector<std::string> shared_memory_files(int domain) {
    std::vector<std::string> files;
    const int first = 7400 + 250 * domain;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", error)) {
        std::string name = entry.path().filename().string();
        if (name.rfind("sem.", 0) == 0) {
            name = name.substr(4);
        }
        if (name.rfind("fastrtps_port", 0) != 0) {
            continue;
        }
        const std::string digits = name.substr(13, name.find('_', 13) - 13);
        if (digits.empty() || digits.size() > 5 ||
            digits.find_first_not_of("0123456789") != std::string::npos) {
            continue;
        }
        const int port = std::stoi(digits);
        if (port >= first && port < first + 250) {
            files.push_back(entry.path().string());
        }
    }
    return files;
}

std::string scenario_path(const std::string& name) {
    return std::string(TRAJSWARM_DEPLOY_DIR) + "/scenarios/" + name + ".yaml";
}

namespace {

std::vector<std::string> plan_common(const PlanArguments& p) {
    std::vector<std::string> argv = {TRAJSWARM_CLI_PATH,
                                     "plan",
                                     "--scenario",
                                     scenario_path(p.scenario),
                                     "--algorithm",
                                     p.algorithm,
                                     "--seed",
                                     std::to_string(p.seed),
                                     "--max-evaluations",
                                     std::to_string(p.max_evaluations),
                                     "--out",
                                     p.out};
    for (const std::string& parameter : p.parameters) {
        argv.push_back("--param");
        argv.push_back(parameter);
    }
    return argv;
}

}  // namespace

std::vector<std::string> coordinator_command(int domain, const std::string& state_dir) {
    return {TRAJSWARM_CLI_PATH,     "coordinator", "--domain",
            std::to_string(domain), "--state-dir", state_dir};
}

std::vector<std::string> worker_command(int domain, int threads, const std::string& name) {
    return {TRAJSWARM_CLI_PATH,      "worker", "--domain", std::to_string(domain), "--threads",
            std::to_string(threads), "--name", name};
}

std::vector<std::string> distributed_plan_command(int domain, const PlanArguments& plan) {
    std::vector<std::string> argv = plan_common(plan);
    argv.insert(argv.end(), {"--domain", std::to_string(domain), "--timeout", "100"});
    if (!plan.request_id.empty())
        argv.insert(argv.end(), {"--request-id", plan.request_id});
    return argv;
}

std::vector<std::string> in_process_plan_command(const PlanArguments& plan) {
    std::vector<std::string> argv = plan_common(plan);
    argv.insert(argv.end(), {"--in-process", "--threads", "1"});
    return argv;
}

std::vector<std::string> watch_command(int domain, const std::string& request_id) {
    return {TRAJSWARM_CLI_PATH, "watch",    "--request",
            request_id,         "--domain", std::to_string(domain)};
}

std::vector<std::string> cancel_command(int domain, const std::string& request_id) {
    return {TRAJSWARM_CLI_PATH, "cancel", request_id, "--domain", std::to_string(domain)};
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

nlohmann::json read_json(const std::string& path) {
    const std::string text = read_file(path);
    if (text.empty())
        return nlohmann::json();
    return nlohmann::json::parse(text, nullptr, false);
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
    std::vector<nlohmann::json> lines;
    std::size_t start = 0;
    for (;;) {
        const std::size_t end = text.find('\n', start);
        if (end == std::string::npos)
            break;
        nlohmann::json line =
            nlohmann::json::parse(text.substr(start, end - start), nullptr, false);
        if (!line.is_discarded())
            lines.push_back(std::move(line));
        start = end + 1;
    }
    return lines;
}

bool wait_until(const std::function<bool()>& condition, milliseconds timeout, milliseconds period) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        if (condition())
            return true;
        if (Clock::now() >= deadline)
            return false;
        std::this_thread::sleep_for(period);
    }
}

nlohmann::json comparable_result(const std::string& out_directory) {
    nlohmann::json result = read_json(out_directory + "/result.json");
    if (result.is_object()) {
        for (const char* key : {"wall_seconds", "evaluation_seconds", "threads"})
            result.erase(key);
    }
    return result;
}

std::string tail(const std::string& text, std::size_t lines) {
    std::vector<std::string> all;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        all.push_back(line);
    std::string out;
    for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i)
        out += all[i] + "\n";
    return out;
}

}  // namespace trajswarm::coordinator::test
