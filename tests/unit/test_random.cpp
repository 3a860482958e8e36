// The PRNG under every engine (core/random.hpp): the reference generators' outputs, the moments
// of its variates, its portable elementary functions against libm, bulk normals and its state
// through bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "optimizer_test_support.hpp"
#include "trajswarm/core/random.hpp"

namespace trajswarm {
namespace {

using namespace test;  // sphere, rosenbrock, rastrigin, box, drive, expect_same_run

// ---------------------------------------------------------------------------------------------
// Random.

std::uint64_t reference_rotl(std::uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
}

TEST(Random, MatchesTheReferenceGenerators) {
    // splitmix64 from state 0: published first outputs.
    Random seeded(0);
    ByteWriter writer;
    seeded.write(writer);
    ByteReader reader(writer.bytes());
    EXPECT_EQ(reader.read_u64(), 0xe220a8397b1dcdafULL);
    EXPECT_EQ(reader.read_u64(), 0x6e789e6aa1b965f4ULL);
    EXPECT_EQ(reader.read_u64(), 0x06c45d188009454fULL);

    // xoshiro256** from state {1, 2, 3, 4} against a transcription of the reference C code.
    ByteWriter state;
    for (std::uint64_t word : {1ULL, 2ULL, 3ULL, 4ULL}) {
        state.write_u64(word);
    }
    state.write_u8(0);
    state.write_f64(0.0);
    ByteReader state_reader(state.bytes());
    Random generator;
    generator.read(state_reader);
    std::uint64_t s[4] = {1, 2, 3, 4};
    const auto reference_next = [&s] {
        const std::uint64_t result = reference_rotl(s[1] * 5, 7) * 9;
        const std::uint64_t t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = reference_rotl(s[3], 45);
        return result;
    };
    EXPECT_EQ(reference_next(), 11520u);  // rotl(2 * 5, 7) * 9, by hand
    EXPECT_EQ(generator.next_u64(), 11520u);
    for (int i = 0; i < 1000; ++i) {
        ASSERT_EQ(generator.next_u64(), reference_next()) << i;
    }
}

TEST(Random, VariatesHaveTheRightMoments) {
    Random random(2024);
    const int n = 400000;
    double sum = 0.0, sum2 = 0.0, sum4 = 0.0, uniform_sum = 0.0, uniform_sum2 = 0.0;
    std::vector<int> bins(7, 0);
    for (int i = 0; i < n; ++i) {
        const double z = random.normal();
        sum += z;
        sum2 += z * z;
        sum4 += z * z * z * z;
        const double u = random.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        uniform_sum += u;
        uniform_sum2 += u * u;
        ++bins[random.below(7)];
        const double ranged = random.uniform(-2.0, 3.0);
        ASSERT_GE(ranged, -2.0);
        ASSERT_LT(ranged, 3.0);
    }
    EXPECT_NEAR(sum / n, 0.0, 0.01);
    EXPECT_NEAR(sum2 / n, 1.0, 0.01);
    EXPECT_NEAR(sum4 / n, 3.0, 0.06);
    EXPECT_NEAR(uniform_sum / n, 0.5, 0.003);
    EXPECT_NEAR(uniform_sum2 / n, 1.0 / 3.0, 0.003);
    double chi2 = 0.0;
    for (int count : bins) {
        const double expected = n / 7.0;
        chi2 += (count - expected) * (count - expected) / expected;
    }
    EXPECT_LT(chi2, 22.5);  // 6 degrees of freedom, p = 0.001
    EXPECT_EQ(random.uniform(4.0, 4.0), 4.0);
    EXPECT_EQ(random.below(1), 0u);
}

TEST(Random, PortableElementaryFunctionsAgreeWithLibm) {
    Random random(5);
    auto ulps = [](double a, double b) {
        return std::fabs(a - b) / (std::nextafter(std::fabs(b), kInf) - std::fabs(b));
    };
    for (int i = 0; i < 100000; ++i) {
        const double x =
            std::ldexp(1.0 + random.uniform(), static_cast<int>(random.below(2000)) - 1000);
        ASSERT_LE(ulps(portable_log(x), std::log(x)), 4.0) << x;
        const double y = random.uniform(-700.0, 700.0);
        ASSERT_LE(ulps(portable_exp(y), std::exp(y)), 1.0) << y;  // fdlibm's bound
        const double b = random.uniform(0.0, 10.0);
        const double e = random.uniform(-3.0, 3.0);
        ASSERT_LE(ulps(portable_pow(b, e), std::pow(b, e)), 64.0) << b << "^" << e;
    }
    EXPECT_EQ(portable_log(1.0), 0.0);
    EXPECT_EQ(portable_log(0.0), -kInf);
    EXPECT_TRUE(std::isnan(portable_log(-1.0)));
    EXPECT_EQ(portable_exp(0.0), 1.0);
    EXPECT_EQ(portable_exp(-800.0), 0.0);
    EXPECT_EQ(portable_exp(800.0), kInf);
    EXPECT_EQ(portable_pow(0.0, 0.5), 0.0);
    EXPECT_EQ(portable_pow(3.0, 0.0), 1.0);
}

TEST(Random, NormalsEqualSuccessiveNormalCalls) {
    // Counts around the chunk of 16 pairs, odd and even, starting with and without a spare.
    for (const std::size_t count : {0, 1, 2, 3, 31, 32, 33, 34, 100}) {
        for (const bool spare : {false, true}) {
            Random bulk(123 + count);
            Random single(123 + count);
            if (spare) {
                EXPECT_TRUE(bitwise_equal(bulk.normal(), single.normal()));
            }
            std::vector<double> values(count + 1, -7.0);
            bulk.normals(values.data(), count);
            for (std::size_t i = 0; i < count; ++i) {
                ASSERT_TRUE(bitwise_equal(values[i], single.normal())) << count << " " << i;
            }
            EXPECT_EQ(values[count], -7.0);  // nothing written past count
            EXPECT_TRUE(bulk == single) << count;
            EXPECT_TRUE(bitwise_equal(bulk.normal(), single.normal()));
        }
    }
}

TEST(Random, StateRoundTripsThroughBytes) {
    Random original(77);
    original.normal();  // leaves a cached spare variate
    ByteWriter writer;
    original.write(writer);
    ByteReader reader(writer.bytes());
    Random copy;
    copy.read(reader);
    EXPECT_TRUE(copy == original);
    for (int i = 0; i < 100; ++i) {
        ASSERT_TRUE(bitwise_equal(copy.normal(), original.normal()));
    }
}

}  // namespace
}  // namespace trajswarm
