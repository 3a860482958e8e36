#include "cpu_affinity.hpp"

#include <dirent.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <memory>

#include "cli_common.hpp"
#include "trajswarm/core/error.hpp"

namespace trajswarm::cli {
namespace {

// Digits only: no sign, no spaces, no hex; at most CPU_SETSIZE - 1.
bool parse_cpu_number(const std::string& text, int& cpu) {
    if (text.empty() || text.size() > 6 ||
        !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        return false;
    }
    cpu = std::atoi(text.c_str());
    return true;
}

cpu_set_t calling_thread_affinity() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) {
        const int error = errno;
        throw Error(std::string("cannot read this process's CPU affinity: ") +
                    std::strerror(error));
    }
    return set;
}

UsageError not_a_cpu_list(const std::string& text, const std::string& option) {
    return UsageError(option + ": '" + text + "' is not a CPU list (examples: 0, 0,2, 0-3)");
}

}  // namespace

std::vector<int> parse_cpu_list(const std::string& text, const std::string& option) {
    std::vector<int> cpus;
    std::size_t begin = 0;
    while (true) {
        const std::size_t end = std::min(text.find(',', begin), text.size());
        const std::string item = text.substr(begin, end - begin);
        const std::size_t dash = item.find('-');
        int first = 0;
        int last = 0;
        const bool ok = dash == std::string::npos
                            ? parse_cpu_number(item, first) && ((last = first), true)
                            : parse_cpu_number(item.substr(0, dash), first) &&
                                  parse_cpu_number(item.substr(dash + 1), last) && first <= last;
        if (!ok) {
            throw not_a_cpu_list(text, option);
        }
        if (last >= CPU_SETSIZE) {
            throw UsageError(option + ": CPU " + std::to_string(last) +
                             " is beyond the largest CPU number supported (" +
                             std::to_string(CPU_SETSIZE - 1) + ")");
        }
        for (int cpu = first; cpu <= last; ++cpu) {
            cpus.push_back(cpu);
        }
        if (end == text.size()) {
            break;
        }
        begin = end + 1;
    }
    std::sort(cpus.begin(), cpus.end());
    cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
    return cpus;
}

std::string format_cpu_list(const std::vector<int>& cpus) {
    std::string text;
    for (std::size_t i = 0; i < cpus.size();) {
        std::size_t j = i;
        while (j + 1 < cpus.size() && cpus[j + 1] == cpus[j] + 1) {
            ++j;
        }
        text += (text.empty() ? "" : ",") + std::to_string(cpus[i]);
        if (j > i) {
            text += "-" + std::to_string(cpus[j]);
        }
        i = j + 1;
    }
    return text;
}

std::vector<int> allowed_cpus() {
    const cpu_set_t set = calling_thread_affinity();
    std::vector<int> cpus;
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
        if (CPU_ISSET(cpu, &set)) {
            cpus.push_back(cpu);
        }
    }
    return cpus;
}

void pin_process_to_cpus(const std::vector<int>& cpus, const std::string& option) {
    if (cpus.empty()) {
        throw UsageError(option + ": no CPU given");
    }
    const cpu_set_t before = calling_thread_affinity();
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : cpus) {
        CPU_SET(cpu, &set);
    }
    // The kernel, not our current mask, decides what is usable (as for taskset: CPUs outside the
    // mask we inherited but in our cpuset, isolated CPUs): it keeps the online CPUs of our
    // cpuset, so a CPU missing when read back cannot be used.
    const int refused = sched_setaffinity(0, sizeof set, &set) != 0 ? errno : 0;
    const std::vector<int> kept = refused == 0 ? allowed_cpus() : std::vector<int>{};
    if (kept != cpus) {
        sched_setaffinity(0, sizeof before, &before);
        std::vector<int> missing;
        std::set_difference(cpus.begin(), cpus.end(), kept.begin(), kept.end(),
                            std::back_inserter(missing));
        throw UsageError(option + ": CPU" + (missing.size() > 1 ? "s " : " ") +
                         format_cpu_list(missing) + (missing.size() > 1 ? " are" : " is") +
                         " not available to this process (offline, absent or outside its "
                         "cpuset; it may use " +
                         format_cpu_list(allowed_cpus()) + " now)");
    }
    // sched_setaffinity() sets one thread: every other thread that exists now is listed here.
    std::unique_ptr<DIR, int (*)(DIR*)> tasks(opendir("/proc/self/task"), closedir);
    if (!tasks) {
        const int error = errno;
        throw Error(std::string("cannot list this process's threads: ") + std::strerror(error));
    }
    while (true) {
        errno = 0;
        const dirent* entry = readdir(tasks.get());
        if (entry == nullptr) {
            if (errno != 0) {
                const int error = errno;
                throw Error(std::string("cannot list this process's threads: ") +
                            std::strerror(error));
            }
            break;
        }
        const pid_t tid = static_cast<pid_t>(std::atol(entry->d_name));
        if (tid <= 0) {
            continue;  // "." and ".."
        }
        if (sched_setaffinity(tid, sizeof set, &set) != 0 && errno != ESRCH) {
            const int error = errno;
            throw Error("cannot restrict thread " + std::to_string(tid) + " to CPUs " +
                        format_cpu_list(cpus) + ": " + std::strerror(error));
        }
    }
}

}  // namespace trajswarm::cli
