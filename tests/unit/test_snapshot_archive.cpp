// SnapshotArchive (core/snapshot_archive.hpp): one field list written and read back gives the
// same values and exactly the bytes of writing the fields one by one with ByteWriter; reading
// rejects an out-of-range enum, an implausible length and a truncated stream with an Error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/core/random.hpp"
#include "trajswarm/core/snapshot_archive.hpp"

namespace trajswarm {
namespace {

enum class Colour : std::uint8_t { red = 0, green = 1, blue = 2 };

struct Record {
    bool flag = false;
    std::uint8_t byte = 0;
    std::uint64_t count = 0;
    std::size_t index = 0;
    double value = 0.0;
    std::string text;
    std::vector<double> values;
    Colour colour = Colour::red;
    std::vector<std::uint64_t> ids;
    std::vector<double> costs;
    Random random{1};

    // The one list.
    void fields(SnapshotArchive& archive) {
        archive.field(flag);
        archive.field(byte);
        archive.field(count);
        archive.field(index);
        archive.field(value);
        archive.field(text);
        archive.field(values);
        archive.enumeration(colour, Colour::blue, "colour");
        const std::uint64_t n = archive.parallel_length(16, ids, costs);
        for (std::size_t i = 0; i < n; ++i) {
            archive.field(ids[i]);
            archive.field(costs[i]);
        }
        archive.field(random);
    }
};

Record sample() {
    Record r;
    r.flag = true;
    r.byte = 200;
    r.count = 0x0102030405060708ULL;
    r.index = 42;
    r.value = -0.0;
    r.text = "cmaes";
    r.values = {1.5, -2.25, 1e300};
    r.colour = Colour::blue;
    r.ids = {7, 8};
    r.costs = {0.5, 3.0};
    r.random = Random(99);
    r.random.uniform();  // a state that is not a fresh seed's
    return r;
}

std::vector<std::uint8_t> write(Record& record) {
    ByteWriter writer;
    SnapshotArchive archive(writer);
    record.fields(archive);
    return writer.release();
}

TEST(SnapshotArchive, WritesTheBytesOfAFieldByFieldWriter) {
    Record record = sample();
    ByteWriter expected;
    expected.write_u8(1);
    expected.write_u8(200);
    expected.write_u64(0x0102030405060708ULL);
    expected.write_u64(42);
    expected.write_f64(-0.0);
    expected.write_string("cmaes");
    expected.write_f64_vector({1.5, -2.25, 1e300});
    expected.write_u8(2);
    expected.write_u64(2);
    expected.write_u64(7);
    expected.write_f64(0.5);
    expected.write_u64(8);
    expected.write_f64(3.0);
    record.random.write(expected);
    EXPECT_EQ(write(record), expected.bytes());
}

TEST(SnapshotArchive, ReadsBackWhatItWrote) {
    Record original = sample();
    const std::vector<std::uint8_t> bytes = write(original);
    Record restored;
    ByteReader reader(bytes);
    SnapshotArchive archive(reader);
    EXPECT_TRUE(archive.reading());
    restored.fields(archive);
    reader.expect_end();
    EXPECT_EQ(restored.flag, true);
    EXPECT_EQ(restored.byte, 200);
    EXPECT_EQ(restored.count, 0x0102030405060708ULL);
    EXPECT_EQ(restored.index, 42u);
    EXPECT_TRUE(std::signbit(restored.value));
    EXPECT_EQ(restored.text, "cmaes");
    EXPECT_EQ(restored.values, original.values);
    EXPECT_EQ(restored.colour, Colour::blue);
    EXPECT_EQ(restored.ids, original.ids);
    EXPECT_EQ(restored.costs, original.costs);
    EXPECT_TRUE(restored.random == original.random);
    EXPECT_EQ(write(restored), bytes);
}

TEST(SnapshotArchive, RejectsAnEnumBeyondItsLastValue) {
    ByteWriter writer;
    writer.write_u8(3);
    const std::vector<std::uint8_t> bytes = writer.release();
    ByteReader reader(bytes);
    SnapshotArchive archive(reader);
    Colour colour = Colour::red;
    try {
        archive.enumeration(colour, Colour::blue, "colour");
        ADD_FAILURE() << "expected an Error";
    } catch (const Error& error) {
        EXPECT_EQ(std::string(error.what()), "restore: corrupt colour");
    }
    EXPECT_EQ(colour, Colour::red);  // untouched
}

TEST(SnapshotArchive, RejectsALengthTheDataCannotHold) {
    // A count of three records of at least 16 bytes each (little-endian 3), then only 40 bytes.
    std::vector<std::uint8_t> bytes(8 + 40, 0);
    bytes[0] = 3;
    ByteReader reader(bytes);
    SnapshotArchive archive(reader);
    std::vector<std::uint64_t> ids;
    std::vector<double> costs;
    EXPECT_THROW(archive.parallel_length(16, ids, costs), Error);
    EXPECT_TRUE(ids.empty());
}

TEST(SnapshotArchive, RejectsEveryTruncation) {
    Record original = sample();
    const std::vector<std::uint8_t> bytes = write(original);
    for (std::size_t size = 0; size < bytes.size(); ++size) {
        const std::vector<std::uint8_t> prefix(bytes.begin(), bytes.begin() + size);
        ByteReader reader(prefix);
        SnapshotArchive archive(reader);
        Record restored;
        EXPECT_THROW(restored.fields(archive), Error) << size;
    }
}

}  // namespace
}  // namespace trajswarm
