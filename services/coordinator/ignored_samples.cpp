#include "ignored_samples.hpp"

#include <spdlog/spdlog.h>

namespace trajswarm::coordinator {

void IgnoredSamples::note(const std::string& kind, const std::string& detail) {
    const std::uint64_t count = ++counts_[kind];
    if (count <= 10 || count % 1000 == 0) {
        spdlog::warn("ignored {}: {} ({} so far)", kind, detail, count);
    }
}

std::uint64_t IgnoredSamples::count(const std::string& kind) const {
    const auto it = counts_.find(kind);
    return it == counts_.end() ? 0 : it->second;
}

}  // namespace trajswarm::coordinator
