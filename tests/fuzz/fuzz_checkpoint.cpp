// The coordinator's checkpoint reader (services/coordinator/checkpoint.*) on a file's bytes, and
// the optimiser snapshot inside it (PlanSession::restore), as a restarted coordinator reads them.
// The first byte chooses how the rest is used: even, as the whole file (what a damaged file
// gives); odd, as the body of a file whose magic, version and checksum are made valid here, so
// that the fuzzer gets past the checksum into the fields. Any outcome but a checkpoint or an
// Error is a finding.
#include <cstdint>
#include <memory>
#include <vector>

#include "coordinator/checkpoint.hpp"
#include "fuzz_target.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/plan_session.hpp"

namespace {

// checkpoint.cpp's checksum (word-wise FNV-1a), repeated here: the reader keeps it private.
std::uint64_t checksum(const std::uint8_t* data, std::size_t size) {
    constexpr std::uint64_t kPrime = 0x100000001b3ULL;
    std::uint64_t hash = 0xcbf29ce484222325ULL ^ size;
    std::size_t i = 0;
    for (; i + 8 <= size; i += 8) {
        std::uint64_t word = 0;
        for (int k = 0; k < 8; ++k)
            word |= static_cast<std::uint64_t>(data[i + k]) << (8 * k);
        hash = (hash ^ word) * kPrime;
        hash ^= hash >> 29;
    }
    for (; i < size; ++i)
        hash = (hash ^ data[i]) * kPrime;
    return hash;
}

void append_u64(std::vector<std::uint8_t>& bytes, std::uint64_t value) {
    for (int k = 0; k < 8; ++k)
        bytes.push_back(static_cast<std::uint8_t>(value >> (8 * k)));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0)
        return 0;
    std::vector<std::uint8_t> file;
    if (data[0] % 2 == 0) {
        file.assign(data + 1, data + size);
    } else {
        append_u64(file, 0x31544b43534a5254ULL);  // "TRJSCKT1"
        append_u64(file, 2);                      // the version this coordinator reads
        file.insert(file.end(), data + 1, data + size);
        append_u64(file, checksum(file.data(), file.size()));
    }
    try {
        const trajswarm::coordinator::Checkpoint checkpoint =
            trajswarm::coordinator::decode_checkpoint(file);
        if (!checkpoint.finished && !checkpoint.session.empty()) {
            const std::unique_ptr<trajswarm::PlanSession> session =
                trajswarm::PlanSession::restore(checkpoint.session);
            (void)session->pending();
        }
    } catch (const trajswarm::Error&) {
    }
    return 0;
}
