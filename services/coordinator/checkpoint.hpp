#pragma once
// Per-request checkpoints in a state directory, so that a restarted coordinator resumes every
// unfinished request bit-identically. Two slot files per request, written in turn in place after
// every completed iteration, each with a sequence number and a trailing checksum: a crash while
// one slot is written leaves the other, the previous checkpoint, intact, and the loader takes the
// valid slot with the highest sequence. (Not fsync'ed: a power loss may lose the latest
// iterations, which are then simply recomputed.) Writing in place rather than renaming a fresh
// file over the old one avoids ext4 starting a write-back at every iteration.
//
// A finished request keeps its file with `finished` set and the final state: a request that is
// re-delivered after a restart is recognised (and answered with its final status) instead of
// being run again. The coordinator removes those records once they are older than its
// --keep-finished (default a day; CoordinatorConfig::keep_finished_seconds).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "protocol/plan_request.hpp"

namespace trajswarm::coordinator {

struct Checkpoint {
    std::uint64_t sequence = 0;  // set by CheckpointStore::save: which slot is the latest
    PlanRequestData request;
    std::uint64_t problem_revision = 1;    // of the Problem published for it
    std::uint64_t next_batch_id = 0;       // batch ids stay unique across restarts
    double evaluation_seconds = 0.0;       // worker time spent on it, summed
    std::uint32_t max_worker_threads = 0;  // most worker threads seen at once
    std::vector<std::uint8_t> session;     // PlanSession::serialize()
    bool finished = false;
    std::uint32_t final_state = 0;  // trajswarm_idl::PlanState of a finished request
    std::string final_reason;
};

std::vector<std::uint8_t> encode_checkpoint(const Checkpoint& checkpoint);
// Throws Error for a truncated, corrupt or foreign file content.
Checkpoint decode_checkpoint(const std::vector<std::uint8_t>& bytes);

// The trailing checksum of a checkpoint file over its first `size` bytes (FNV-1a's mixing on
// 8-byte little-endian words, then the remaining bytes): detects a damaged or truncated file.
std::uint64_t checkpoint_checksum(const std::uint8_t* data, std::size_t size);

// $XDG_STATE_HOME/trajswarm, else $HOME/.local/state/trajswarm, else ./trajswarm-state.
std::string default_state_directory();

class CheckpointStore {
  public:
    // Creates the directory (and parents) if needed and takes an exclusive lock on
    // `<directory>/lock` for the store's lifetime (released by the kernel if the process dies),
    // so two coordinators never share one state directory; removes temporaries a killed
    // coordinator left. Throws Error if the directory cannot be created or is locked.
    // At most `max_open_files` slot files stay open between saves (the least recently saved
    // request's are closed first), so that many concurrent requests do not use up descriptors.
    explicit CheckpointStore(std::string directory, std::size_t max_open_files = 64);
    ~CheckpointStore();
    CheckpointStore(const CheckpointStore&) = delete;
    CheckpointStore& operator=(const CheckpointStore&) = delete;

    const std::string& directory() const { return directory_; }
    // The slot files of a request: "request-<fnv1a of the id, hex>.ckpt" (slot 0) and
    // "request-<...>.1.ckpt" (slot 1).
    std::string path_for(const std::string& request_id, int slot = 0) const;

    // Writes the request's next checkpoint into the slot not holding the latest one (the
    // sequence continues from what load_all() found). Throws Error on I/O failure.
    void save(const Checkpoint& checkpoint) const;
    void remove(const std::string& request_id) const;
    // Seconds since the request's newest slot file was last written (a finished record is
    // written once, at the end); 0 if it has no file.
    double age_seconds(const std::string& request_id) const;

    struct Loaded {
        std::vector<Checkpoint> checkpoints;
        std::vector<std::string> problems;  // files that could not be read, with the reason
    };
    // The latest valid slot of every request in the directory, sorted by file name (leftover
    // temporaries ignored). A request none of whose slots is valid is a problem.
    Loaded load_all() const;

  private:
    struct Slots {
        std::uint64_t sequence = 0;  // of the latest checkpoint written or found
        int next = 0;                // the slot the next save writes
        // Kept open between saves (one pwrite per iteration instead of open, write, truncate,
        // close); closed once a finished record is written, on remove() and by the destructor.
        int fd[2] = {-1, -1};
        std::size_t size[2] = {0, 0};  // bytes in each open file; a shorter save truncates
        std::uint64_t last_save = 0;   // save_count_ at this request's latest save
    };
    static void close_files(Slots& slots);
    // Closes the files of the least recently saved requests other than `keep` until fewer than
    // max_open_files_ are open.
    void make_room_for_a_file(const Slots& keep) const;
    void write_slot(const Checkpoint& checkpoint, Slots& slots) const;
    std::string directory_;
    int lock_fd_ = -1;
    std::size_t max_open_files_;
    mutable std::uint64_t save_count_ = 0;
    mutable std::map<std::string, Slots> slots_;  // by request id
    mutable std::vector<std::uint8_t> buffer_;    // the last encoding, reused by the next save
};

}  // namespace trajswarm::coordinator
