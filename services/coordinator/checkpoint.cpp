#include "checkpoint.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

#include "trajswarm/byte_stream.hpp"
#include "trajswarm/error.hpp"

namespace trajswarm::coordinator {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kCheckpointMagic = 0x31544b43534a5254ULL;  // "TRJSCKT1"
// Version 2: word-wise checksum (a checkpoint is written every iteration; byte-wise FNV-1a over
// the whole file was a measurable share of the coordinator's time per iteration).
constexpr std::uint64_t kCheckpointVersion = 2;
constexpr char kExtension[] = ".ckpt";

std::string hex(std::uint64_t value) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
    return text;
}

// FNV-1a's mixing applied to 8-byte little-endian words (then the remaining bytes): detects a
// damaged or truncated file, eight times fewer multiplications than byte-wise FNV-1a.
std::uint64_t checksum(const std::uint8_t* data, std::size_t size) {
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

std::uint64_t read_u64_at(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
    std::uint64_t value = 0;
    for (int k = 0; k < 8; ++k) {
        value |= static_cast<std::uint64_t>(bytes[offset + k]) << (8 * k);
    }
    return value;
}

}  // namespace

std::vector<std::uint8_t> encode_checkpoint(const Checkpoint& checkpoint) {
    ByteWriter writer;
    writer.write_u64(kCheckpointMagic);
    writer.write_u64(kCheckpointVersion);
    write_request(writer, checkpoint.request);
    writer.write_u64(checkpoint.problem_revision);
    writer.write_u64(checkpoint.next_batch_id);
    writer.write_f64(checkpoint.evaluation_seconds);
    writer.write_u64(checkpoint.max_worker_threads);
    writer.write_bytes(checkpoint.session);
    writer.write_u8(checkpoint.finished ? 1 : 0);
    writer.write_u64(checkpoint.final_state);
    writer.write_string(checkpoint.final_reason);
    std::vector<std::uint8_t> bytes = writer.release();
    ByteWriter trailer;
    trailer.write_u64(checksum(bytes.data(), bytes.size()));
    bytes.insert(bytes.end(), trailer.bytes().begin(), trailer.bytes().end());
    return bytes;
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
    if (read_u64_at(bytes, bytes.size() - 8) != checksum(bytes.data(), bytes.size() - 8)) {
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

CheckpointStore::CheckpointStore(std::string directory) : directory_(std::move(directory)) {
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
    if (lock_fd_ >= 0) {
        ::close(lock_fd_);  // releases the lock
    }
}

std::string CheckpointStore::path_for(const std::string& request_id) const {
    const auto* data = reinterpret_cast<const std::uint8_t*>(request_id.data());
    return directory_ + "/request-" + hex(fnv1a(data, request_id.size())) + kExtension;
}

void CheckpointStore::save(const Checkpoint& checkpoint) const {
    const std::vector<std::uint8_t> bytes = encode_checkpoint(checkpoint);
    const std::string path = path_for(checkpoint.request.request_id);
    const std::string temporary = path + ".tmp." + std::to_string(::getpid());
    std::FILE* file = std::fopen(temporary.c_str(), "wb");
    if (file == nullptr) {
        throw Error("checkpoint '" + temporary + "': cannot open (" + std::strerror(errno) + ")");
    }
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
    const bool closed = std::fclose(file) == 0;
    if (!written || !closed) {
        std::remove(temporary.c_str());
        throw Error("checkpoint '" + temporary + "': write failed");
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        const std::string reason = std::strerror(errno);
        std::remove(temporary.c_str());
        throw Error("checkpoint '" + path + "': rename failed (" + reason + ")");
    }
}

void CheckpointStore::remove(const std::string& request_id) const {
    std::error_code error;
    fs::remove(path_for(request_id), error);
}

CheckpointStore::Loaded CheckpointStore::load_all() const {
    Loaded loaded;
    std::vector<std::string> files;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(directory_, error)) {
        if (entry.is_regular_file() && entry.path().extension() == kExtension) {
            files.push_back(entry.path().string());
        }
    }
    if (error) {
        loaded.problems.push_back(directory_ + ": " + error.message());
    }
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
        std::ifstream in(file, std::ios::binary);
        const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                              std::istreambuf_iterator<char>());
        try {
            loaded.checkpoints.push_back(decode_checkpoint(bytes));
        } catch (const std::exception& e) {
            loaded.problems.push_back(file + ": " + e.what());
        }
    }
    return loaded;
}

}  // namespace trajswarm::coordinator
