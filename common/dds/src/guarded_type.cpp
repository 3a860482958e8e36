#include "trajswarm/dds/guarded_type.hpp"

namespace trajswarm::dds {
namespace {
std::atomic<std::uint64_t> g_refused{0};
}  // namespace

std::uint64_t refused_samples() {
    return g_refused.load();
}

void note_refused_sample(const std::string& type_name, const std::string& why) {
    const std::uint64_t count = ++g_refused;
    if (count <= 10 || count % 1000 == 0) {
        spdlog::warn("dropped a received '{}' sample: {} ({} dropped so far)", type_name, why,
                     count);
    }
}

}  // namespace trajswarm::dds
