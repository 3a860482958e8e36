#pragma once
// The optimisers' only source of randomness: xoshiro256** (Blackman & Vigna, "Scrambled linear
// pseudorandom number generators", ACM TOMS 2021) seeded through splitmix64, with our own uniform
// and normal variates. std:: distributions are deliberately not used: their algorithms differ
// between standard libraries, and the state of this generator serialises as five plain words.
//
// The variates are built from IEEE basic operations only (+ - * / sqrt are correctly rounded
// everywhere). The logarithm the normal variate needs, and the exp/pow some operators need, come
// from portable_log/portable_exp/portable_pow below rather than from libm, whose last-bit results
// vary between C libraries. They are accurate to a few ulp (exp to 1 ulp, after fdlibm), which is
// ample for shaping variates.
#include <array>
#include <cstddef>
#include <cstdint>

#include "trajswarm/core/byte_stream.hpp"

namespace trajswarm {

// Natural logarithm; log(0) = -inf, log(x < 0) = NaN, log(inf) = inf.
double portable_log(double x);
// e^x; underflows to 0 below about -745, overflows to inf above about 709.78.
double portable_exp(double x);
// base^exponent for base > 0 (as exp(exponent * log(base))); 0^e = 0 for e > 0, 1 for e == 0.
double portable_pow(double base, double exponent);

class Random {
  public:
    explicit Random(std::uint64_t seed = 0);

    // Uniform 64-bit word. Inline (like uniform()): the engines draw several per coordinate, and
    // a call per draw kept the state in memory instead of registers.
    std::uint64_t next_u64() {
        const std::uint64_t result = rotate_left(state_[1] * 5, 7) * 9;
        const std::uint64_t t = state_[1] << 17;
        state_[2] ^= state_[0];
        state_[3] ^= state_[1];
        state_[1] ^= state_[2];
        state_[0] ^= state_[3];
        state_[2] ^= t;
        state_[3] = rotate_left(state_[3], 45);
        return result;
    }
    // Uniform in [0, 1), 53 random bits.
    double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
    // Uniform in [low, high) for low < high; returns low when low == high.
    double uniform(double low, double high);
    // Uniform integer in [0, count), unbiased (rejection); count must be >= 1.
    std::uint64_t below(std::uint64_t count);
    // Standard normal by Marsaglia's polar method; caches the second variate of each pair.
    double normal();
    // The next count normal() values, bit for bit, into out; faster for long runs because the
    // pairs' logarithms, independent of one another, are computed together.
    void normals(double* out, std::size_t count);

    void write(ByteWriter& writer) const;
    void read(ByteReader& reader);

    bool operator==(const Random& other) const;
    bool operator!=(const Random& other) const { return !(*this == other); }

  private:
    // One accepted point of the polar method: u, v uniform in the unit disc minus the origin.
    void draw_polar_pair(double& u, double& v, double& radius_squared);

    static std::uint64_t rotate_left(std::uint64_t value, int bits) {
        return (value << bits) | (value >> (64 - bits));
    }

    std::array<std::uint64_t, 4> state_{};
    bool has_spare_normal_ = false;
    double spare_normal_ = 0.0;
};

}  // namespace trajswarm
