// ByteWriter/ByteReader: the little-endian snapshot encoding, its fast paths and buffer reuse.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

// The encoding written out by hand: length, then each double's bits, least significant byte first.
std::vector<std::uint8_t> reference_encoding(const std::vector<double>& values) {
    std::vector<std::uint8_t> bytes;
    auto put = [&](std::uint64_t word) {
        for (int k = 0; k < 8; ++k) {
            bytes.push_back(static_cast<std::uint8_t>(word >> (8 * k)));
        }
    };
    put(values.size());
    for (double value : values) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &value, sizeof bits);
        put(bits);
    }
    return bytes;
}

TEST(ByteStream, VectorOfDoublesIsLittleEndianBitPatterns) {
    ByteWriter one;
    one.write_f64_vector({1.0});
    EXPECT_EQ(one.bytes(),
              (std::vector<std::uint8_t>{1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f}));

    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> uniform(-1e6, 1e6);
    for (std::size_t size : {0u, 1u, 3u, 64u, 1000u}) {
        std::vector<double> values(size);
        for (double& value : values) {
            value = uniform(random);
        }
        if (size >= 3) {
            values[0] = -0.0;
            values[1] = std::numeric_limits<double>::quiet_NaN();
            values[2] = -std::numeric_limits<double>::infinity();
        }
        ByteWriter writer;
        writer.write_f64_vector(values);
        ASSERT_EQ(writer.bytes(), reference_encoding(values)) << size;

        const std::vector<std::uint8_t> bytes = writer.release();
        ByteReader reader(bytes);
        const std::vector<double> back = reader.read_f64_vector();
        reader.expect_end();
        ASSERT_EQ(back.size(), size);
        for (std::size_t i = 0; i < size; ++i) {
            std::uint64_t a = 0;
            std::uint64_t b = 0;
            std::memcpy(&a, &values[i], 8);
            std::memcpy(&b, &back[i], 8);
            EXPECT_EQ(a, b) << "element " << i << " of " << size;
        }
    }
}

TEST(ByteStream, TruncatedVectorIsAnErrorNotAnOverread) {
    ByteWriter writer;
    writer.write_f64_vector({1.0, 2.0, 3.0});
    std::vector<std::uint8_t> bytes = writer.release();
    bytes.resize(bytes.size() - 1);
    ByteReader reader(bytes);
    EXPECT_THROW(reader.read_f64_vector(), Error);
}

TEST(ByteStream, SectionIsEncodedLikeWriteBytes) {
    ByteWriter inner;
    inner.write_u64(42);
    inner.write_string("engine");
    ByteWriter copied;
    copied.write_u8(9);
    copied.write_bytes(inner.bytes());

    ByteWriter in_place;
    in_place.write_u8(9);
    const std::size_t start = in_place.begin_section();
    in_place.write_u64(42);
    in_place.write_string("engine");
    in_place.end_section(start);
    EXPECT_EQ(in_place.bytes(), copied.bytes());

    const std::vector<std::uint8_t> bytes = in_place.release();
    ByteReader reader(bytes);
    EXPECT_EQ(reader.read_u8(), 9);
    const std::string section = reader.read_string();
    EXPECT_EQ(std::vector<std::uint8_t>(section.begin(), section.end()), inner.bytes());
    reader.expect_end();
}

TEST(ByteStream, ReusedStorageStartsEmptyAndKeepsItsCapacity) {
    ByteWriter first;
    first.write_f64_vector(std::vector<double>(500, 2.5));
    std::vector<std::uint8_t> storage = first.release();
    const std::size_t capacity = storage.capacity();
    const std::uint8_t* data = storage.data();

    ByteWriter second(std::move(storage));
    EXPECT_TRUE(second.bytes().empty());
    second.write_u64(7);
    EXPECT_EQ(second.bytes(), (std::vector<std::uint8_t>{7, 0, 0, 0, 0, 0, 0, 0}));
    const std::vector<std::uint8_t> reused = second.release();
    EXPECT_EQ(reused.capacity(), capacity);
    EXPECT_EQ(reused.data(), data);  // no new buffer
}

}  // namespace
}  // namespace trajswarm
