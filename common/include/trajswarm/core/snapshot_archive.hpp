#pragma once
// One field list for both directions of an optimiser snapshot. A record's fields are named once,
// in a function that takes a SnapshotArchive: an archive made over a ByteWriter writes them
// (serialize), one made over a ByteReader reads them back into the same variables (restore). The
// encodings are ByteWriter's and ByteReader's (core/byte_stream.hpp), so the bytes are exactly
// those of writing the fields one by one.
//
// Reading throws Error on truncated or implausible data (ByteReader's checks, and the checks an
// engine adds under reading()); writing only reads the variables it is given. As with
// Boost.Serialization's serialize(), the field function is therefore not const, and a const
// object is written through const_cast (Optimizer::write_snapshot).
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "trajswarm/core/byte_stream.hpp"
#include "trajswarm/core/random.hpp"

namespace trajswarm {

class SnapshotArchive {
  public:
    explicit SnapshotArchive(ByteWriter& writer) : writer_(&writer) {}
    explicit SnapshotArchive(ByteReader& reader) : reader_(&reader) {}

    bool reading() const { return reader_ != nullptr; }
    // The stream underneath, for a field with an encoding of its own (a nested snapshot).
    ByteWriter& writer() { return *writer_; }
    ByteReader& reader() { return *reader_; }

    // One byte, 0 or 1 (read: any non-zero byte is true).
    void field(bool& flag) {
        std::uint8_t byte = flag ? 1 : 0;
        field(byte);
        flag = byte != 0;
    }
    void field(std::uint8_t& value) {
        transfer(value, &ByteWriter::write_u8, &ByteReader::read_u8);
    }
    // A 64-bit count or id (std::uint64_t, std::size_t), 8 bytes little-endian.
    template <typename T, std::enable_if_t<std::is_unsigned_v<T> && sizeof(T) == 8, int> = 0>
    void field(T& value) {
        transfer(value, &ByteWriter::write_u64, &ByteReader::read_u64);
    }
    void field(double& value) { transfer(value, &ByteWriter::write_f64, &ByteReader::read_f64); }
    void field(std::string& text) {
        transfer(text, &ByteWriter::write_string, &ByteReader::read_string);
    }
    void field(std::vector<double>& values) {
        transfer(values, &ByteWriter::write_f64_vector, &ByteReader::read_f64_vector);
    }
    // The generator's state (Random::write / Random::read).
    void field(Random& random) {
        if (writer_ != nullptr) {
            random.write(*writer_);
        } else {
            random.read(*reader_);
        }
    }

    // An enum stored in one byte; reading throws Error("restore: corrupt <what>") for a value
    // above `last`.
    template <typename E>
    void enumeration(E& value, E last, const char* what) {
        std::uint8_t byte = static_cast<std::uint8_t>(value);
        field(byte);
        if (reading()) {
            if (byte > static_cast<std::uint8_t>(last)) {
                throw Error(std::string("restore: corrupt ") + what);
            }
            value = static_cast<E>(byte);
        }
    }

    // The element count of a sequence that follows: written as is; read with the check that
    // `count` elements of at least element_bytes each fit in the remaining data.
    void length(std::uint64_t& count, std::uint64_t element_bytes) {
        if (writer_ != nullptr) {
            writer_->write_u64(count);
        } else {
            count = reader_->read_length(element_bytes);
        }
    }

    // The common length of parallel vectors (one record per index, its fields spread over the
    // vectors): written from the first; reading resizes every one of them to the count read.
    template <typename First, typename... Rest>
    std::uint64_t parallel_length(std::uint64_t element_bytes, First& first, Rest&... rest) {
        std::uint64_t count = first.size();
        length(count, element_bytes);
        if (reading()) {
            first.resize(count);
            (rest.resize(count), ...);
        }
        return count;
    }

    // A count, then every item through element(item); reading resizes `items` to the count first.
    template <typename T, typename Element>
    void sequence(std::vector<T>& items, std::uint64_t element_bytes, Element&& element) {
        parallel_length(element_bytes, items);
        for (T& item : items) {
            element(item);
        }
    }

  private:
    template <typename T, typename Write, typename Read>
    void transfer(T& value, Write write, Read read) {
        if (writer_ != nullptr) {
            (writer_->*write)(value);
        } else {
            value = static_cast<T>((reader_->*read)());
        }
    }

    ByteWriter* writer_ = nullptr;
    ByteReader* reader_ = nullptr;
};

}  // namespace trajswarm
