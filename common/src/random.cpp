#include "trajswarm/random.hpp"

#include <cmath>
#include <limits>

namespace trajswarm {
namespace {

// ln 2 split so that k * kLn2High is exact for the exponents that occur (Cody & Waite).
constexpr double kLn2High = 6.93147180369123816490e-01;
constexpr double kLn2Low = 1.90821492927058770002e-10;
constexpr double kInverseLn2 = 1.44269504088896338700e+00;
constexpr double kSqrtHalf = 0.70710678118654752440;

std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

std::uint64_t rotate_left(std::uint64_t value, int bits) {
    return (value << bits) | (value >> (64 - bits));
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
    int exponent = 0;
    double mantissa = std::frexp(x, &exponent);  // exact: [0.5, 1)
    if (mantissa < kSqrtHalf) {
        mantissa *= 2.0;
        --exponent;
    }
    // log(m) = 2 atanh(s) with s = (m - 1) / (m + 1), |s| <= 0.1716: the odd series converges
    // below double precision by the s^25 term.
    const double s = (mantissa - 1.0) / (mantissa + 1.0);
    const double s2 = s * s;
    double series = 1.0 / 25.0;
    for (int odd = 23; odd >= 3; odd -= 2) {
        series = 1.0 / odd + s2 * series;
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
    // x = k ln2 + r with |r| <= ln2 / 2; e^r by its Taylor series (degree 14 term < 1e-17).
    const double k = std::floor(x * kInverseLn2 + 0.5);
    const double r = (x - k * kLn2High) - k * kLn2Low;
    double series = 1.0;
    for (int n = 14; n >= 1; --n) {
        series = 1.0 + series * r / n;
    }
    return std::ldexp(series, static_cast<int>(k));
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

std::uint64_t Random::next_u64() {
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

double Random::uniform() {
    return static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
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

double Random::normal() {
    if (has_spare_normal_) {
        has_spare_normal_ = false;
        return spare_normal_;
    }
    double u = 0.0;
    double v = 0.0;
    double radius_squared = 0.0;
    do {
        u = 2.0 * uniform() - 1.0;
        v = 2.0 * uniform() - 1.0;
        radius_squared = u * u + v * v;
    } while (radius_squared >= 1.0 || radius_squared == 0.0);
    const double factor = std::sqrt(-2.0 * portable_log(radius_squared) / radius_squared);
    spare_normal_ = v * factor;
    has_spare_normal_ = true;
    return u * factor;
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
