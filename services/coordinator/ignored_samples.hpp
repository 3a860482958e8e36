#pragma once
// Samples the coordinator ignores (answers and heartbeats from participants that are not who
// they claim, ...): counted per kind, the first ten of each kind logged, then every 1000th, so
// that a flood cannot flood the log.
#include <cstdint>
#include <map>
#include <string>

namespace trajswarm::coordinator {

class IgnoredSamples {
  public:
    void note(const std::string& kind, const std::string& detail);
    std::uint64_t count(const std::string& kind) const;

  private:
    std::map<std::string, std::uint64_t> counts_;
};

}  // namespace trajswarm::coordinator
