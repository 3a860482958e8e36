#include "trajswarm/core/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

namespace trajswarm {
namespace {

// ln 2 split so that k * kLn2High is exact for the exponents that occur (Cody & Waite).
constexpr double kLn2High = 6.93147180369123816490e-01;
constexpr double kLn2Low = 1.90821492927058770002e-10;
constexpr double kInverseLn2 = 1.44269504088896338700e+00;
constexpr double kSqrtHalf = 0.70710678118654752440;
constexpr std::uint64_t kMantissaMask = (std::uint64_t{1} << 52) - 1;
constexpr std::uint64_t kHalfExponentBits = std::uint64_t{1022} << 52;  // 0.5 <= m < 1

// 1/25, 1/23, ..., 1/3: the atanh series' coefficients, in Horner order (rounded as 1.0 / odd).
constexpr double kInverseOdd[] = {1.0 / 25, 1.0 / 23, 1.0 / 21, 1.0 / 19, 1.0 / 17, 1.0 / 15,
                                  1.0 / 13, 1.0 / 11, 1.0 / 9,  1.0 / 7,  1.0 / 5,  1.0 / 3};

// fdlibm's e_exp.c coefficients: R(t) ~ 2 + P1 t + ... + P5 t^5 on [0, (ln2 / 2)^2].
constexpr double kExpP1 = 1.66666666666666019037e-01;
constexpr double kExpP2 = -2.77777777770155933842e-03;
constexpr double kExpP3 = 6.61375632143793436117e-05;
constexpr double kExpP4 = -1.65339022054652515390e-06;
constexpr double kExpP5 = 4.13813679705723846039e-08;

std::uint64_t to_bits(double value) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    return bits;
}

double from_bits(std::uint64_t bits) {
    double value = 0.0;
    std::memcpy(&value, &bits, sizeof value);
    return value;
}

std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

}  // namespace

double portable_log(double x) {
    if (std::isnan(x) || x < 0.0) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    if (x == 0.0) {
        return -std::numeric_limits<double>::infinity();
    }
    if (std::isinf(x)) {
        return x;
    }
    // x = mantissa * 2^exponent with mantissa in [0.5, 1), as std::frexp gives it; read from the
    // bits for normal numbers (frexp is a library call, and this runs once per normal pair).
    int exponent = 0;
    double mantissa = 0.0;
    const std::uint64_t bits = to_bits(x);
    const int biased_exponent = static_cast<int>(bits >> 52);  // x > 0: no sign bit
    if (biased_exponent == 0) {
        mantissa = std::frexp(x, &exponent);  // subnormal
    } else {
        mantissa = from_bits((bits & kMantissaMask) | kHalfExponentBits);
        exponent = biased_exponent - 1022;
    }
    if (mantissa < kSqrtHalf) {
        mantissa *= 2.0;
        --exponent;
    }
    // log(m) = 2 atanh(s) with s = (m - 1) / (m + 1), |s| <= 0.1716: the odd series converges
    // below double precision by the s^25 term.
    const double s = (mantissa - 1.0) / (mantissa + 1.0);
    const double s2 = s * s;
    double series = kInverseOdd[0];
    for (std::size_t i = 1; i < sizeof(kInverseOdd) / sizeof(kInverseOdd[0]); ++i) {
        series = kInverseOdd[i] + s2 * series;
    }
    const double log_mantissa = 2.0 * s + 2.0 * s * s2 * series;
    const double k = static_cast<double>(exponent);
    return k * kLn2High + (k * kLn2Low + log_mantissa);
}

double portable_exp(double x) {
    if (std::isnan(x)) {
        return x;
    }
    if (x > 709.782712893384) {
        return std::numeric_limits<double>::infinity();
    }
    if (x < -745.1332191019412) {
        return 0.0;
    }
    // fdlibm's e_exp.c (Sun, 1993), error < 1 ulp: x = k ln2 + r with |r| <= ln2 / 2, then
    // e^r = 1 + 2r / (R(r^2) - r) with R's remez polynomial, in the form below (one division).
    const int k = static_cast<int>(x * kInverseLn2 + (x < 0.0 ? -0.5 : 0.5));
    const double high = x - k * kLn2High;  // exact
    const double low = k * kLn2Low;
    const double r = high - low;
    const double t = r * r;
    const double c = r - t * (kExpP1 + t * (kExpP2 + t * (kExpP3 + t * (kExpP4 + t * kExpP5))));
    const double y = 1.0 - ((low - (r * c) / (2.0 - c)) - high);
    if (k >= -1021 && k <= 1023) {
        return y * from_bits(static_cast<std::uint64_t>(k + 1023) << 52);  // exact scaling
    }
    return std::ldexp(y, k);  // overflow edge or subnormal result: one rounding
}

double portable_pow(double base, double exponent) {
    if (std::isnan(base) || std::isnan(exponent) || base < 0.0) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    if (exponent == 0.0) {
        return 1.0;
    }
    if (base == 0.0) {
        return exponent > 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
    }
    return portable_exp(exponent * portable_log(base));
}

Random::Random(std::uint64_t seed) {
    std::uint64_t mixer = seed;
    for (std::uint64_t& word : state_) {
        word = splitmix64(mixer);
    }
}

double Random::uniform(double low, double high) {
    if (!(low < high)) {
        return low;
    }
    const double value = low + (high - low) * uniform();
    // Rounding can land exactly on high; keep the half-open promise.
    return value < high ? value : std::nextafter(high, low);
}

std::uint64_t Random::below(std::uint64_t count) {
    if (count <= 1) {
        return 0;
    }
    // Reject the lowest (2^64 mod count) words so that every residue is equally likely.
    const std::uint64_t threshold = (0 - count) % count;
    for (;;) {
        const std::uint64_t word = next_u64();
        if (word >= threshold) {
            return word % count;
        }
    }
}

void Random::draw_polar_pair(double& u, double& v, double& radius_squared) {
    do {
        u = 2.0 * uniform() - 1.0;
        v = 2.0 * uniform() - 1.0;
        radius_squared = u * u + v * v;
    } while (radius_squared >= 1.0 || radius_squared == 0.0);
}

double Random::normal() {
    if (has_spare_normal_) {
        has_spare_normal_ = false;
        return spare_normal_;
    }
    double u = 0.0;
    double v = 0.0;
    double radius_squared = 0.0;
    draw_polar_pair(u, v, radius_squared);
    const double factor = std::sqrt(-2.0 * portable_log(radius_squared) / radius_squared);
    spare_normal_ = v * factor;
    has_spare_normal_ = true;
    return u * factor;
}

void Random::normals(double* out, std::size_t count) {
    std::size_t next = 0;
    if (count > 0 && has_spare_normal_) {
        out[next++] = spare_normal_;
        has_spare_normal_ = false;
    }
    constexpr std::size_t kChunkPairs = 16;
    double u[kChunkPairs];
    double v[kChunkPairs];
    double radius_squared[kChunkPairs];
    while (next < count) {
        // The chunk's draws in normal()'s order first, then the factors, whose logarithms overlap.
        const std::size_t pairs = std::min(kChunkPairs, (count - next + 1) / 2);
        for (std::size_t p = 0; p < pairs; ++p) {
            draw_polar_pair(u[p], v[p], radius_squared[p]);
        }
        for (std::size_t p = 0; p < pairs; ++p) {
            const double factor =
                std::sqrt(-2.0 * portable_log(radius_squared[p]) / radius_squared[p]);
            out[next++] = u[p] * factor;
            if (next < count) {
                out[next++] = v[p] * factor;
            } else {
                spare_normal_ = v[p] * factor;
                has_spare_normal_ = true;
            }
        }
    }
}

void Random::write(ByteWriter& writer) const {
    for (std::uint64_t word : state_) {
        writer.write_u64(word);
    }
    writer.write_u8(has_spare_normal_ ? 1 : 0);
    writer.write_f64(spare_normal_);
}

void Random::read(ByteReader& reader) {
    for (std::uint64_t& word : state_) {
        word = reader.read_u64();
    }
    has_spare_normal_ = reader.read_u8() != 0;
    spare_normal_ = reader.read_f64();
}

bool Random::operator==(const Random& other) const {
    return state_ == other.state_ && has_spare_normal_ == other.has_spare_normal_ &&
           (!has_spare_normal_ || spare_normal_ == other.spare_normal_);
}

}  // namespace trajswarm
