#pragma once
// Minimal little-endian binary writer/reader for optimiser snapshots. Doubles are stored as their
// IEEE-754 bit patterns, so a restored value is bit-identical (NaN payloads and -0.0 included).
// A reader that runs out of bytes or meets an implausible length throws Error instead of reading
// past the end, so a truncated or corrupt snapshot is reported, never undefined behaviour.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

// Doubles and u64s are stored little-endian; on a little-endian host a vector is one memcpy.
inline constexpr bool kLittleEndianHost = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

class ByteWriter {
  public:
    ByteWriter() = default;
    // Writes into `storage` (cleared, its capacity kept): a caller that encodes every iteration
    // hands the same buffer back each time instead of growing a new one.
    explicit ByteWriter(std::vector<std::uint8_t> storage) : bytes_(std::move(storage)) {
        bytes_.clear();
    }

    void write_u8(std::uint8_t value) { bytes_.push_back(value); }

    // Appends go through insert(), never resize(): resize would zero the new bytes first, and
    // a checkpoint rewrites about 100 kB every iteration.
    void write_u64(std::uint64_t value) {
        std::uint8_t le[8];
        for (int k = 0; k < 8; ++k) {
            le[k] = static_cast<std::uint8_t>(value >> (8 * k));
        }
        bytes_.insert(bytes_.end(), le, le + 8);
    }

    void write_f64(double value) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &value, sizeof bits);
        write_u64(bits);
    }

    void write_string(const std::string& text) {
        write_u64(text.size());
        bytes_.insert(bytes_.end(), text.begin(), text.end());
    }

    void write_f64_vector(const std::vector<double>& values) {
        write_u64(values.size());
        // One copy for the whole vector: snapshots of large populations are written every
        // iteration by the coordinator's checkpoints.
        if constexpr (kLittleEndianHost) {
            const auto* first = reinterpret_cast<const std::uint8_t*>(values.data());
            bytes_.insert(bytes_.end(), first, first + 8 * values.size());
        } else {
            const std::size_t at = bytes_.size();
            bytes_.resize(at + 8 * values.size());
            std::uint8_t* out = bytes_.data() + at;
            for (double value : values) {
                std::uint64_t bits = 0;
                std::memcpy(&bits, &value, sizeof bits);
                for (int k = 0; k < 8; ++k) {
                    *out++ = static_cast<std::uint8_t>(bits >> (8 * k));
                }
            }
        }
    }

    // Same encoding as write_string (length, then the bytes).
    void write_bytes(const std::vector<std::uint8_t>& data) {
        write_u64(data.size());
        bytes_.insert(bytes_.end(), data.begin(), data.end());
    }

    // A length-prefixed section (the encoding of write_bytes) whose content is written in place:
    // begin_section() returns its start, end_section() fills in its length.
    std::size_t begin_section() {
        write_u64(0);
        return bytes_.size();
    }
    void end_section(std::size_t start) {
        const std::uint64_t size = bytes_.size() - start;
        for (int k = 0; k < 8; ++k) {
            bytes_[start - 8 + static_cast<std::size_t>(k)] =
                static_cast<std::uint8_t>(size >> (8 * k));
        }
    }

    const std::vector<std::uint8_t>& bytes() const { return bytes_; }
    std::vector<std::uint8_t> release() { return std::move(bytes_); }

  private:
    std::vector<std::uint8_t> bytes_;
};

class ByteReader {
  public:
    explicit ByteReader(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}

    std::uint8_t read_u8() {
        require(1);
        return bytes_[position_++];
    }

    std::uint64_t read_u64() {
        require(8);
        std::uint64_t value = 0;
        for (int shift = 0; shift < 64; shift += 8) {
            value |= static_cast<std::uint64_t>(bytes_[position_++]) << shift;
        }
        return value;
    }

    double read_f64() {
        const std::uint64_t bits = read_u64();
        double value = 0.0;
        std::memcpy(&value, &bits, sizeof value);
        return value;
    }

    std::string read_string() {
        const std::uint64_t size = read_length(1);
        std::string text(bytes_.begin() + static_cast<std::ptrdiff_t>(position_),
                         bytes_.begin() + static_cast<std::ptrdiff_t>(position_ + size));
        position_ += size;
        return text;
    }

    std::vector<double> read_f64_vector() {
        const std::uint64_t size = read_length(8);
        std::vector<double> values(size);
        if constexpr (kLittleEndianHost) {
            if (size != 0) {
                std::memcpy(values.data(), bytes_.data() + position_, 8 * size);
            }
            position_ += 8 * size;
        } else {
            for (double& value : values) {
                value = read_f64();
            }
        }
        return values;
    }

    // Reads an element count and checks that that many elements of element_bytes can follow.
    std::uint64_t read_length(std::uint64_t element_bytes) {
        const std::uint64_t size = read_u64();
        if (element_bytes != 0 && size > remaining() / element_bytes) {
            throw Error("corrupt snapshot: length " + std::to_string(size) + " at byte " +
                        std::to_string(position_) + " exceeds the remaining data");
        }
        return size;
    }

    std::size_t remaining() const { return bytes_.size() - position_; }

    void expect_end() const {
        if (remaining() != 0) {
            throw Error("corrupt snapshot: " + std::to_string(remaining()) +
                        " unexpected trailing bytes");
        }
    }

  private:
    void require(std::size_t count) const {
        if (remaining() < count) {
            throw Error("corrupt snapshot: truncated at byte " + std::to_string(position_));
        }
    }

    const std::vector<std::uint8_t>& bytes_;
    std::size_t position_ = 0;
};

}  // namespace trajswarm
