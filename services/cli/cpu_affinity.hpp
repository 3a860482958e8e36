#pragma once
// `--cpus LIST` of the long-running subcommands (coordinator, worker): restricts the whole
// process, Fast DDS's threads included, to some CPUs, as `taskset -c LIST` would. On a host that
// runs the coordinator and several workers, one worker per CPU keeps each worker's DDS threads
// on the core where its evaluation thread waits for them (docs/benchmarks.md).
#include <string>
#include <vector>

namespace trajswarm::cli {

// Parses a CPU list in the kernel's format ("0", "0,2", "0-3", "1-2,5") into sorted CPU numbers
// without duplicates. Throws UsageError, naming `option`, for anything else.
std::vector<int> parse_cpu_list(const std::string& text, const std::string& option);

// The kernel's format again: "0-3,5" for {0, 1, 2, 3, 5}.
std::string format_cpu_list(const std::vector<int>& cpus);

// The CPUs the calling thread may run on now (at most CPU_SETSIZE, 1024).
std::vector<int> allowed_cpus();

// Restricts every thread of this process to `cpus` (sorted, as parse_cpu_list returns them);
// threads started later inherit that. Call it before other threads start: one created while it
// runs may keep the old mask. Throws UsageError, naming `option`, if the kernel will not run the
// process on one of `cpus` (offline, absent, outside its cpuset; the affinity is then left as it
// was), Error if a thread cannot be restricted.
void pin_process_to_cpus(const std::vector<int>& cpus, const std::string& option);

}  // namespace trajswarm::cli
