#include "checkpoint.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <system_error>
#include <utility>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/error.hpp"

namespace trajswarm::coordinator {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kCheckpointMagic = 0x31544b43534a5254ULL;  // "TRJSCKT1"
// Version 2: a sequence number (two slots per request) and a word-wise checksum (a checkpoint is
// written every iteration; byte-wise FNV-1a over the whole file was a measurable share of the
// coordinator's time per iteration). Version 3: the request's torque limits and cancel token
// digest.
constexpr std::uint64_t kCheckpointVersion = 3;
constexpr char kExtension[] = ".ckpt";

std::string hex(std::uint64_t value) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
    return text;
}

std::uint64_t read_u64_at(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
    std::uint64_t value = 0;
    for (int k = 0; k < 8; ++k) {
        value |= static_cast<std::uint64_t>(bytes[offset + k]) << (8 * k);
    }
    return value;
}

}  // namespace

// Eight times fewer multiplications than byte-wise FNV-1a.
std::uint64_t checkpoint_checksum(const std::uint8_t* data, std::size_t size) {
    constexpr std::uint64_t kPrime = 0x100000001b3ULL;
    std::uint64_t hash = 0xcbf29ce484222325ULL ^ size;
    std::size_t i = 0;
    for (; i + 8 <= size; i += 8) {
        std::uint64_t word = 0;
        for (int k = 0; k < 8; ++k) {
            word |= static_cast<std::uint64_t>(data[i + k]) << (8 * k);
        }
        hash = (hash ^ word) * kPrime;
        hash ^= hash >> 29;
    }
    for (; i < size; ++i) {
        hash = (hash ^ data[i]) * kPrime;
    }
    return hash;
}

namespace {

// Appends the encoding to `writer` (whose buffer the store reuses: a checkpoint is written every
// iteration).
void encode_with_sequence(const Checkpoint& checkpoint, std::uint64_t sequence,
                          ByteWriter& writer) {
    writer.write_u64(kCheckpointMagic);
    writer.write_u64(kCheckpointVersion);
    writer.write_u64(sequence);
    write_request(writer, checkpoint.request);
    writer.write_u64(checkpoint.problem_revision);
    writer.write_u64(checkpoint.next_batch_id);
    writer.write_f64(checkpoint.evaluation_seconds);
    writer.write_u64(checkpoint.max_worker_threads);
    writer.write_bytes(checkpoint.session);
    writer.write_u8(checkpoint.finished ? 1 : 0);
    writer.write_u64(checkpoint.final_state);
    writer.write_string(checkpoint.final_reason);
    writer.write_u64(checkpoint_checksum(writer.bytes().data(), writer.bytes().size()));
}

}  // namespace

std::vector<std::uint8_t> encode_checkpoint(const Checkpoint& checkpoint) {
    ByteWriter writer;
    encode_with_sequence(checkpoint, checkpoint.sequence, writer);
    return writer.release();
}

Checkpoint decode_checkpoint(const std::vector<std::uint8_t>& bytes) {
    if (bytes.size() < 24) {
        throw Error("checkpoint: truncated (" + std::to_string(bytes.size()) + " bytes)");
    }
    // Magic and version first, so that a file of another version says so.
    if (read_u64_at(bytes, 0) != kCheckpointMagic) {
        throw Error("checkpoint: not a trajswarm coordinator checkpoint");
    }
    const std::uint64_t version = read_u64_at(bytes, 8);
    if (version != kCheckpointVersion) {
        throw Error("checkpoint: unsupported version " + std::to_string(version) +
                    " (this coordinator reads version " + std::to_string(kCheckpointVersion) + ")");
    }
    if (read_u64_at(bytes, bytes.size() - 8) !=
        checkpoint_checksum(bytes.data(), bytes.size() - 8)) {
        throw Error("checkpoint: checksum mismatch (damaged or truncated file)");
    }
    const std::vector<std::uint8_t> body(bytes.begin(), bytes.end() - 8);
    ByteReader reader(body);
    reader.read_u64();  // magic and version, checked above
    const std::uint64_t version_again = reader.read_u64();
    if (version_again != kCheckpointVersion) {
        throw Error("checkpoint: unsupported version " + std::to_string(version_again));
    }
    Checkpoint checkpoint;
    checkpoint.sequence = reader.read_u64();
    checkpoint.request = read_request(reader);
    checkpoint.problem_revision = reader.read_u64();
    checkpoint.next_batch_id = reader.read_u64();
    checkpoint.evaluation_seconds = reader.read_f64();
    checkpoint.max_worker_threads = static_cast<std::uint32_t>(reader.read_u64());
    const std::string session = reader.read_string();
    checkpoint.session.assign(session.begin(), session.end());
    checkpoint.finished = reader.read_u8() != 0;
    checkpoint.final_state = static_cast<std::uint32_t>(reader.read_u64());
    checkpoint.final_reason = reader.read_string();
    reader.expect_end();
    return checkpoint;
}

std::string default_state_directory() {
    const char* state_home = std::getenv("XDG_STATE_HOME");
    if (state_home != nullptr && state_home[0] != '\0') {
        return std::string(state_home) + "/trajswarm";
    }
    const char* home = std::getenv("HOME");
    if (home != nullptr && home[0] != '\0') {
        return std::string(home) + "/.local/state/trajswarm";
    }
    return "trajswarm-state";
}

CheckpointStore::CheckpointStore(std::string directory, std::size_t max_open_files)
    : directory_(std::move(directory)), max_open_files_(std::max<std::size_t>(2, max_open_files)) {
    if (directory_.empty()) {
        throw Error("state directory: empty path");
    }
    std::error_code error;
    fs::create_directories(directory_, error);
    if (error || !fs::is_directory(directory_)) {
        throw Error("state directory '" + directory_ + "': cannot create it (" +
                    (error ? error.message() : std::string("not a directory")) + ")");
    }
    const std::string lock_path = directory_ + "/lock";
    lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd_ < 0) {
        throw Error("state directory '" + directory_ + "': cannot open its lock file (" +
                    std::strerror(errno) + ")");
    }
    if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
        ::close(lock_fd_);
        lock_fd_ = -1;
        throw Error("state directory '" + directory_ +
                    "' is in use by another coordinator (its lock file is held)");
    }
    // Temporaries of a checkpoint write that a killed coordinator never renamed.
    for (const auto& entry : fs::directory_iterator(directory_, error)) {
        if (entry.path().filename().string().find(std::string(kExtension) + ".tmp.") !=
            std::string::npos) {
            fs::remove(entry.path(), error);
        }
    }
}

CheckpointStore::~CheckpointStore() {
    for (auto& [id, slots] : slots_) {
        close_files(slots);
    }
    if (lock_fd_ >= 0) {
        ::close(lock_fd_);  // releases the lock
    }
}

std::string CheckpointStore::path_for(const std::string& request_id, int slot) const {
    const auto* data = reinterpret_cast<const std::uint8_t*>(request_id.data());
    return directory_ + "/request-" + hex(fnv1a(data, request_id.size())) +
           (slot == 0 ? "" : ".1") + kExtension;
}

void CheckpointStore::make_room_for_a_file(const Slots& keep) const {
    for (;;) {
        std::size_t open = 0;
        Slots* oldest = nullptr;
        for (auto& [id, slots] : slots_) {
            const std::size_t mine = (slots.fd[0] >= 0 ? 1 : 0) + (slots.fd[1] >= 0 ? 1 : 0);
            open += mine;
            if (mine > 0 && &slots != &keep &&
                (oldest == nullptr || slots.last_save < oldest->last_save)) {
                oldest = &slots;
            }
        }
        if (open < max_open_files_ || oldest == nullptr) {
            return;
        }
        close_files(*oldest);
    }
}

void CheckpointStore::close_files(Slots& slots) {
    for (int& fd : slots.fd) {
        if (fd >= 0) {
            ::close(fd);
            fd = -1;
        }
    }
}

void CheckpointStore::save(const Checkpoint& checkpoint) const {
    Slots& slots = slots_[checkpoint.request.request_id];
    try {
        write_slot(checkpoint, slots);
    } catch (...) {
        if (checkpoint.finished) {
            close_files(slots);  // not written again: its descriptors would stay open for ever
        }
        throw;
    }
}

void CheckpointStore::write_slot(const Checkpoint& checkpoint, Slots& slots) const {
    ByteWriter writer(std::move(buffer_));
    encode_with_sequence(checkpoint, slots.sequence + 1, writer);
    buffer_ = writer.release();
    const std::vector<std::uint8_t>& bytes = buffer_;
    const int slot = slots.next;
    const std::string path = path_for(checkpoint.request.request_id, slot);
    int& fd = slots.fd[slot];
    // A file removed behind our back (the state directory cleared by hand): write a new one
    // rather than into the unlinked inode, which a restart would never see.
    struct stat status {};
    if (fd >= 0 && (::fstat(fd, &status) != 0 || status.st_nlink == 0)) {
        ::close(fd);
        fd = -1;
    }
    bool opened = false;
    if (fd < 0) {
        make_room_for_a_file(slots);
        fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
        if (fd < 0) {
            throw Error("checkpoint '" + path + "': cannot open (" + std::strerror(errno) + ")");
        }
        opened = true;  // whatever it held before is of unknown length
    }
    auto fail = [&](const char* what) {
        const std::string reason = std::strerror(errno);
        ::close(fd);
        fd = -1;
        return Error("checkpoint '" + path + "': " + what + " (" + reason + ")");
    };
    std::size_t written = 0;
    while (written < bytes.size()) {
        const ssize_t n = ::pwrite(fd, bytes.data() + written, bytes.size() - written,
                                   static_cast<off_t>(written));
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            throw fail("write failed");
        }
        written += static_cast<std::size_t>(n);
    }
    // Shrinking to a non-zero size (never truncating to zero first) keeps ext4 from forcing a
    // write-back, and a torn write still fails the checksum.
    if ((opened || bytes.size() < slots.size[slot]) &&
        ::ftruncate(fd, static_cast<off_t>(bytes.size())) != 0) {
        throw fail("write failed");
    }
    slots.size[slot] = bytes.size();
    slots.last_save = ++save_count_;
    slots.sequence += 1;
    slots.next = 1 - slot;
    if (checkpoint.finished) {
        close_files(slots);  // a finished record is not written again
    }
}

void CheckpointStore::remove(const std::string& request_id) const {
    if (const auto it = slots_.find(request_id); it != slots_.end()) {
        close_files(it->second);
    }
    std::error_code error;
    fs::remove(path_for(request_id, 0), error);
    fs::remove(path_for(request_id, 1), error);
    slots_.erase(request_id);
}

double CheckpointStore::age_seconds(const std::string& request_id) const {
    double age = -1.0;
    for (int slot = 0; slot < 2; ++slot) {
        std::error_code error;
        const fs::file_time_type written = fs::last_write_time(path_for(request_id, slot), error);
        if (error)
            continue;
        const double seconds =
            std::chrono::duration<double>(fs::file_time_type::clock::now() - written).count();
        age = age < 0.0 ? seconds : std::min(age, seconds);
    }
    return std::max(age, 0.0);
}

CheckpointStore::Loaded CheckpointStore::load_all() const {
    Loaded loaded;
    for (auto& [id, slots] : slots_) {
        close_files(slots);  // the files are read afresh; the next save reopens
    }
    // Slot files grouped by request: "request-<hex>" for both ".ckpt" and ".1.ckpt".
    std::map<std::string, std::vector<std::string>> groups;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(directory_, error)) {
        if (entry.is_regular_file() && entry.path().extension() == kExtension) {
            std::string stem = entry.path().stem().string();
            if (stem.size() > 2 && stem.compare(stem.size() - 2, 2, ".1") == 0) {
                stem.resize(stem.size() - 2);
            }
            groups[stem].push_back(entry.path().string());
        }
    }
    if (error) {
        loaded.problems.push_back(directory_ + ": " + error.message());
    }
    for (auto& [stem, files] : groups) {
        std::sort(files.begin(), files.end());
        std::optional<Checkpoint> latest;
        int latest_slot = 0;
        std::string reasons;
        for (const std::string& file : files) {
            std::ifstream in(file, std::ios::binary);
            const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                                  std::istreambuf_iterator<char>());
            try {
                Checkpoint c = decode_checkpoint(bytes);
                if (!latest || c.sequence > latest->sequence) {
                    latest_slot =
                        file.size() > 7 && file.compare(file.size() - 7, 7, ".1.ckpt") == 0;
                    latest = std::move(c);
                }
            } catch (const std::exception& e) {
                reasons += (reasons.empty() ? "" : "; ") + file + ": " + e.what();
            }
        }
        if (!latest) {
            loaded.problems.push_back(reasons);
            continue;
        }
        // The next save goes to the other slot, so the one just found stays intact.
        Slots& slots = slots_[latest->request.request_id];
        slots.sequence = latest->sequence;
        slots.next = 1 - latest_slot;
        loaded.checkpoints.push_back(std::move(*latest));
    }
    return loaded;
}

}  // namespace trajswarm::coordinator
