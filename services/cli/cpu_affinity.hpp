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

// The CPUs the calling thread may run on.
std::vector<int> allowed_cpus();

// Restricts every thread of this process to `cpus`; threads started later inherit that. Throws
// UsageError, naming `option`, if a CPU is not among allowed_cpus(), Error if the kernel refuses.
void pin_process_to_cpus(const std::vector<int>& cpus, const std::string& option);

}  // namespace trajswarm::cli
