// The coordinator's checkpoint files: round trip, atomic replace, damage detected; the slot files
// it keeps open, their cap, the lock and the temporaries cleaned on open.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "coordinator/checkpoint.hpp"
#include "protocol/request_validation.hpp"
#include "request_samples.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/planning/planner.hpp"

using namespace trajswarm;
using namespace trajswarm::coordinator;
using trajswarm::coordinator::test::valid_request;

namespace {

// Descriptors this process has open (to see which slot files the store keeps open).
std::size_t open_files() {
    std::size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
        (void)entry;
        ++n;
    }
    return n;
}

class CheckpointFiles : public ::testing::Test {
  protected:
    void SetUp() override {
        directory_ = std::filesystem::temp_directory_path() /
                     ("trajswarm_ckpt_test_" + std::to_string(::getpid()));
        std::filesystem::remove_all(directory_);
    }
    void TearDown() override { std::filesystem::remove_all(directory_); }
    std::filesystem::path directory_;
};

TEST_F(CheckpointFiles, RoundTripReplaceAndDamage) {
    const CheckpointStore store((directory_ / "nested" / "state").string());
    EXPECT_TRUE(std::filesystem::is_directory(store.directory()));

    Checkpoint a;
    a.request = valid_request();
    a.request.parameter_names = {"elites"};
    a.request.parameter_values = {-0.0};
    a.request.max_wall_seconds = std::numeric_limits<double>::infinity();
    a.request.torque_limits = {150, 1630, 570, 110, 120, 10};
    ValidatedRequest v = validate_request(valid_request(), {});
    a.session = v.session->serialize();
    a.problem_revision = 3;
    a.next_batch_id = 77;
    a.evaluation_seconds = 1.25;
    a.max_worker_threads = 4;
    store.save(a);

    Checkpoint b = a;
    b.request.request_id = "req/../2 with odd characters";
    b.finished = true;
    b.final_state = 5;
    b.final_reason = "max_evaluations";
    store.save(b);
    a.next_batch_id = 78;  // replaces the first file
    store.save(a);

    CheckpointStore::Loaded loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 2u);
    const Checkpoint* la = nullptr;
    const Checkpoint* lb = nullptr;
    for (const Checkpoint& c : loaded.checkpoints)
        (c.request.request_id == "req-1" ? la : lb) = &c;
    ASSERT_TRUE(la && lb);
    EXPECT_EQ(la->next_batch_id, 78u);
    EXPECT_EQ(la->problem_revision, 3u);
    EXPECT_EQ(la->max_worker_threads, 4u);
    EXPECT_EQ(la->session, a.session);
    EXPECT_EQ(request_fingerprint(la->request), request_fingerprint(a.request));
    EXPECT_TRUE(std::signbit(la->request.parameter_values[0]));  // bits preserved
    EXPECT_EQ(la->request.scenario_yaml, a.request.scenario_yaml);
    EXPECT_EQ(la->request.torque_limits, a.request.torque_limits);
    EXPECT_FALSE(la->finished);
    EXPECT_TRUE(lb->finished);
    EXPECT_EQ(lb->final_state, 5u);
    EXPECT_EQ(lb->final_reason, "max_evaluations");
    EXPECT_EQ(lb->request.request_id, "req/../2 with odd characters");
    EXPECT_NE(request_fingerprint(la->request), request_fingerprint(lb->request));
    // The restored session continues where the saved one was.
    EXPECT_EQ(PlanSession::restore(la->session)->pending().size(), 40u);

    // Damage: a flipped byte and a truncation are reported, the other file still loads.
    std::vector<std::uint8_t> bytes = encode_checkpoint(a);
    bytes[bytes.size() / 2] ^= 1;
    EXPECT_THROW(decode_checkpoint(bytes), Error);
    bytes = encode_checkpoint(a);
    bytes[8] = 1;  // a version-1 file (byte-wise checksum) is named as such, not as damaged
    try {
        decode_checkpoint(bytes);
        ADD_FAILURE() << "a version-1 checkpoint was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("unsupported version 1"), std::string::npos)
            << e.what();
    }
    bytes = encode_checkpoint(a);
    bytes.resize(bytes.size() - 3);
    EXPECT_THROW(decode_checkpoint(bytes), Error);
    const auto write_file = [](const std::string& file, const std::vector<std::uint8_t>& data) {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data.data()), static_cast<long>(data.size()));
    };
    // A torn latest slot (a crash while writing it): the previous checkpoint is loaded.
    ASSERT_TRUE(std::filesystem::exists(store.path_for("req-1", 1)));  // req-1's second save
    write_file(store.path_for("req-1", 1), bytes);
    loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 2u);
    for (const Checkpoint& c : loaded.checkpoints) {
        if (c.request.request_id == "req-1") {
            EXPECT_EQ(c.next_batch_id, 77u);  // the first save's content
            EXPECT_EQ(c.sequence, 1u);
        }
    }
    // The next save goes to the torn slot, keeping the intact one; then it is the latest.
    a.next_batch_id = 79;
    store.save(a);
    loaded = store.load_all();
    for (const Checkpoint& c : loaded.checkpoints) {
        if (c.request.request_id == "req-1") {
            EXPECT_EQ(c.next_batch_id, 79u);
            EXPECT_EQ(c.sequence, 2u);
        }
    }
    // Both slots damaged: reported, the other request still loads.
    write_file(store.path_for("req-1", 0), bytes);
    write_file(store.path_for("req-1", 1), bytes);
    std::ofstream(store.directory() + "/leftover.ckpt.tmp.123") << "partial";
    // A second coordinator cannot open the same state directory while this one holds it.
    EXPECT_THROW(CheckpointStore{store.directory()}, Error);
    loaded = store.load_all();
    ASSERT_EQ(loaded.checkpoints.size(), 1u);
    EXPECT_EQ(loaded.checkpoints[0].request.request_id, b.request.request_id);
    ASSERT_EQ(loaded.problems.size(), 1u);
    EXPECT_NE(loaded.problems[0].find("checksum"), std::string::npos) << loaded.problems[0];

    store.remove("req-1");
    store.remove(b.request.request_id);
    EXPECT_TRUE(store.load_all().checkpoints.empty());
}

// The slot files stay open between saves: a shorter checkpoint written into an open, longer file
// must leave no tail behind, and a finished record (or remove) closes them.
TEST_F(CheckpointFiles, SlotFilesStayOpenShrinkAndCloseWhenFinished) {
    const CheckpointStore store(directory_.string());
    const std::size_t before = open_files();
    Checkpoint c;
    c.request = valid_request();
    c.session = validate_request(valid_request(), {}).session->serialize();
    c.final_reason = std::string(5000, 'x');
    store.save(c);
    store.save(c);  // both slots written and open
    EXPECT_EQ(open_files(), before + 2);
    c.final_reason = "short";
    c.next_batch_id = 5;
    store.save(c);
    store.save(c);  // both slots shorter than before
    EXPECT_EQ(open_files(), before + 2);
    const std::size_t size = encode_checkpoint(c).size();
    EXPECT_EQ(std::filesystem::file_size(store.path_for("req-1", 0)), size);
    EXPECT_EQ(std::filesystem::file_size(store.path_for("req-1", 1)), size);
    CheckpointStore::Loaded loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 1u);
    EXPECT_EQ(loaded.checkpoints[0].final_reason, "short");
    EXPECT_EQ(loaded.checkpoints[0].next_batch_id, 5u);
    EXPECT_EQ(loaded.checkpoints[0].sequence, 4u);
    EXPECT_EQ(open_files(), before);  // load_all closed them: the next save reopens
    store.save(c);
    EXPECT_EQ(open_files(), before + 1);
    // Both files removed by hand while one is open: the next saves write new files (not into
    // the unlinked inode), and the state directory holds the latest checkpoint again.
    std::filesystem::remove(store.path_for("req-1", 0));
    std::filesystem::remove(store.path_for("req-1", 1));
    c.next_batch_id = 6;
    store.save(c);
    store.save(c);
    EXPECT_TRUE(std::filesystem::exists(store.path_for("req-1", 0)));
    EXPECT_TRUE(std::filesystem::exists(store.path_for("req-1", 1)));
    loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 1u);
    EXPECT_EQ(loaded.checkpoints[0].next_batch_id, 6u);
    store.save(c);
    c.finished = true;
    store.save(c);
    EXPECT_EQ(open_files(), before);  // a finished record is final
    store.save(c);
    store.remove("req-1");
    EXPECT_EQ(open_files(), before);
    EXPECT_TRUE(store.load_all().checkpoints.empty());
}

// With more running requests than open files allowed, the least recently saved request's files
// are closed: descriptors stay bounded and every request's latest checkpoint is on disk.
TEST_F(CheckpointFiles, OpenSlotFilesAreCapped) {
    const CheckpointStore store(directory_.string(), 3);
    const std::size_t before = open_files();
    Checkpoint c;
    c.request = valid_request();
    c.session = validate_request(valid_request(), {}).session->serialize();
    std::size_t most = 0;
    for (std::uint64_t round = 1; round <= 4; ++round) {
        for (const char* id : {"a", "b", "c"}) {
            c.request.request_id = id;
            c.next_batch_id = round;
            store.save(c);
            most = std::max(most, open_files() - before);
        }
    }
    EXPECT_EQ(most, 3u);
    const CheckpointStore::Loaded loaded = store.load_all();
    EXPECT_TRUE(loaded.problems.empty());
    ASSERT_EQ(loaded.checkpoints.size(), 3u);
    for (const Checkpoint& latest : loaded.checkpoints) {
        EXPECT_EQ(latest.next_batch_id, 4u) << latest.request.request_id;
        EXPECT_EQ(latest.sequence, 4u) << latest.request.request_id;
    }
}

TEST_F(CheckpointFiles, LockIsReleasedAndTemporariesAreCleanedOnOpen) {
    const std::string dir = (directory_ / "state").string();
    {
        const CheckpointStore first(dir);
        std::ofstream(dir + "/request-00.ckpt.tmp.999") << "partial";
        EXPECT_THROW(CheckpointStore{dir}, Error);
    }
    EXPECT_TRUE(std::filesystem::exists(dir + "/request-00.ckpt.tmp.999"));
    const CheckpointStore second(dir);  // the first one's lock went with it
    EXPECT_FALSE(std::filesystem::exists(dir + "/request-00.ckpt.tmp.999"));
    EXPECT_TRUE(second.load_all().problems.empty());
}

}  // namespace
