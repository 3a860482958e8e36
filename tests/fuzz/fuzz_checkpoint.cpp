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
        append_u64(file, trajswarm::coordinator::checkpoint_checksum(file.data(), file.size()));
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
