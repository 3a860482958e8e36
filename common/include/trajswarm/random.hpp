#pragma once
// The optimisers' only source of randomness: xoshiro256** (Blackman & Vigna, "Scrambled linear
// pseudorandom number generators", ACM TOMS 2021) seeded through splitmix64, with our own uniform
// and normal variates. std:: distributions are deliberately not used: their algorithms differ
// between standard libraries, and the state of this generator serialises as five plain words.
//
// The variates are built from IEEE basic operations only (+ - * / sqrt are correctly rounded
// everywhere). The logarithm the normal variate needs, and the exp/pow some operators need, come
// from portable_log/portable_exp/portable_pow below rather than from libm, whose last-bit results
// vary between C libraries. They are accurate to a few ulp, which is ample for shaping variates.
#include <array>
#include <cstdint>

#include "trajswarm/byte_stream.hpp"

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

    // Uniform 64-bit word.
    std::uint64_t next_u64();
    // Uniform in [0, 1), 53 random bits.
    double uniform();
    // Uniform in [low, high) for low < high; returns low when low == high.
    double uniform(double low, double high);
    // Uniform integer in [0, count), unbiased (rejection); count must be >= 1.
    std::uint64_t below(std::uint64_t count);
    // Standard normal by Marsaglia's polar method; caches the second variate of each pair.
    double normal();

    void write(ByteWriter& writer) const;
    void read(ByteReader& reader);

    bool operator==(const Random& other) const;
    bool operator!=(const Random& other) const { return !(*this == other); }

  private:
    std::array<std::uint64_t, 4> state_{};
    bool has_spare_normal_ = false;
    double spare_normal_ = 0.0;
};

}  // namespace trajswarm
