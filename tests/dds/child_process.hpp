#pragma once
// A started child process for multi-process tests: fork + exec, descriptors >= 3 closed in the
// child (Fast DDS opens its sockets without CLOEXEC: the child would hold the parent's ports and
// show up as their owner). Killed by SIGKILL and reaped on destruction unless already reaped;
// `fastdds shm clean` then removes the segments a killed Fast DDS process leaves.
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace trajswarm::dds::test {

class ChildProcess {
  public:
    explicit ChildProcess(const std::vector<std::string>& argv);
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    pid_t pid() const { return pid_; }
    bool running() const { return pid_ > 0; }
    void send_signal(int signal_number) const;
    // The exit code (128 + signal if killed), or nullopt if it did not exit within `timeout`.
    std::optional<int> wait(std::chrono::milliseconds timeout);

  private:
    pid_t pid_ = -1;
};

// `fastdds shm clean`: the shared memory segments of killed Fast DDS processes.
void clean_shared_memory();

}  // namespace trajswarm::dds::test
