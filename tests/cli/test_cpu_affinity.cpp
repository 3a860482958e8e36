// `--cpus LIST`: the kernel's CPU-list format is parsed exactly, and pinning reaches every thread
// of the process, those that already exist and those started later.
#include "cpu_affinity.hpp"

#include <sched.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cli_common.hpp"

namespace trajswarm::cli {
namespace {

std::vector<int> affinity_of(pid_t tid) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(tid, sizeof set, &set) != 0) {
        return {};
    }
    std::vector<int> cpus;
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
        if (CPU_ISSET(cpu, &set)) {
            cpus.push_back(cpu);
        }
    }
    return cpus;
}

TEST(CpuList, ParsesTheKernelFormat) {
    EXPECT_EQ(parse_cpu_list("0", "--cpus"), (std::vector<int>{0}));
    EXPECT_EQ(parse_cpu_list("3,1", "--cpus"), (std::vector<int>{1, 3}));
    EXPECT_EQ(parse_cpu_list("0-3", "--cpus"), (std::vector<int>{0, 1, 2, 3}));
    EXPECT_EQ(parse_cpu_list("1-2,5,7-8", "--cpus"), (std::vector<int>{1, 2, 5, 7, 8}));
    EXPECT_EQ(parse_cpu_list("2,0-2,2-2", "--cpus"), (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(parse_cpu_list("1023", "--cpus"), (std::vector<int>{CPU_SETSIZE - 1}));
}

TEST(CpuList, RejectsAnythingElseNamingTheOption) {
    for (const char* bad :
         {"",    ",",  "0,", ",0", "0,,1", "-1",  "1-",    "-",       "2-1",  "a",
          "0x1", "+1", " 0", "0 ", "0 1",  "1.5", "0-1-2", "9999999", "1024", "0-1024"}) {
        try {
            parse_cpu_list(bad, "--cpus");
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const UsageError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("--cpus: ", 0), 0u) << e.what();
        }
    }
}

TEST(CpuList, FormatsRunsAsRanges) {
    EXPECT_EQ(format_cpu_list({}), "");
    EXPECT_EQ(format_cpu_list({4}), "4");
    EXPECT_EQ(format_cpu_list({0, 1, 2, 3, 5}), "0-3,5");
    EXPECT_EQ(format_cpu_list({0, 2, 3, 7, 8, 9}), "0,2-3,7-9");
    for (const char* text : {"0", "0-3,5", "1,3,5", "0-1,4-6"}) {
        EXPECT_EQ(format_cpu_list(parse_cpu_list(text, "--cpus")), text);
    }
}

// One past the highest CPU number this kernel could ever bring online; -1 if beyond CPU_SETSIZE.
int absent_cpu() {
    std::ifstream file("/sys/devices/system/cpu/possible");
    std::string possible;
    std::getline(file, possible);
    const int next = parse_cpu_list(possible, "possible").back() + 1;
    return next < CPU_SETSIZE ? next : -1;
}

TEST(CpuAffinity, RefusesACpuThisProcessCannotUseAndKeepsItsAffinity) {
    const std::vector<int> allowed = allowed_cpus();
    ASSERT_FALSE(allowed.empty());
    const int missing = absent_cpu();
    if (missing < 0) {
        GTEST_SKIP() << "every CPU number is possible on this machine";
    }
    try {
        pin_process_to_cpus({allowed.front(), missing}, "--cpus");
        FAIL() << "CPU " << missing << " accepted";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("--cpus: CPU " + std::to_string(missing) +
                                             " is not available"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_EQ(affinity_of(0), allowed) << "a refused list changed the affinity";
}

// Runs `body` in a child process, so that the test binary keeps its own affinity; the child's
// exit code is the result (0: passed).
int in_child(const std::function<int()>& body) {
    const pid_t child = fork();
    if (child < 0) {
        return -1;
    }
    if (child == 0) {
        int code = 99;
        try {
            code = body();
        } catch (...) {
            code = 98;
        }
        _exit(code);
    }
    int status = 0;
    if (waitpid(child, &status, 0) != child || !WIFEXITED(status)) {
        return -2;
    }
    return WEXITSTATUS(status);
}

// As with taskset -c: what counts is what the kernel allows, not the mask the process inherited.
TEST(CpuAffinity, AcceptsACpuOutsideTheInheritedMask) {
    const std::vector<int> allowed = allowed_cpus();
    if (allowed.size() < 2) {
        GTEST_SKIP() << "needs 2 CPUs";
    }
    const int code = in_child([&] {
        cpu_set_t first;
        CPU_ZERO(&first);
        CPU_SET(allowed.front(), &first);
        if (sched_setaffinity(0, sizeof first, &first) != 0)
            return 10;
        pin_process_to_cpus({allowed.back()}, "--cpus");
        return affinity_of(0) == std::vector<int>{allowed.back()} ? 0 : 11;
    });
    EXPECT_EQ(code, 0) << "10: could not narrow the mask, 11: wrong affinity, 98: threw";
}

// A thread started before the call and one started after it both end up on the chosen CPU.
TEST(CpuAffinity, PinsThreadsStartedBeforeAndAfter) {
    const std::vector<int> allowed = allowed_cpus();
    if (allowed.size() < 2) {
        GTEST_SKIP() << "needs 2 CPUs, or pinning to the only one would change nothing";
    }
    const int chosen = allowed.back();
    const int code = in_child([&] {
        std::atomic<pid_t> earlier_tid{0};
        std::atomic<bool> release{false};
        std::thread earlier([&] {
            earlier_tid = static_cast<pid_t>(syscall(SYS_gettid));
            while (!release) {
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
        });
        while (earlier_tid == 0) {
            std::this_thread::yield();
        }
        int result = 0;
        try {
            pin_process_to_cpus({chosen}, "--cpus");
        } catch (...) {
            result = 10;
        }
        std::vector<int> later;
        std::thread([&] { later = affinity_of(0); }).join();
        const std::vector<int> want{chosen};
        if (result == 0 && affinity_of(0) != want)
            result = 11;
        if (result == 0 && affinity_of(earlier_tid) != want)
            result = 12;
        if (result == 0 && later != want)
            result = 13;
        release = true;
        earlier.join();
        return result;
    });
    EXPECT_EQ(code, 0)
        << "10: pinning threw, 11: calling thread, 12: earlier thread, 13: later thread";
}

}  // namespace
}  // namespace trajswarm::cli
