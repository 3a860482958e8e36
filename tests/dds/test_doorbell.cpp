// Doorbell: a ring before the wait is not lost, several rings are one, a ring from another
// thread ends a wait, and a wait with no ring times out.
#include "trajswarm/dds/doorbell.hpp"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

namespace trajswarm::dds {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

TEST(Doorbell, ARingBeforeTheWaitReturnsAtOnce) {
    Doorbell bell;
    bell.ring();
    const Clock::time_point start = Clock::now();
    EXPECT_TRUE(bell.wait(milliseconds(5000)));
    EXPECT_LT(Clock::now() - start, milliseconds(1000));
}

TEST(Doorbell, SeveralRingsAreOneAndThenItTimesOut) {
    Doorbell bell;
    bell.ring();
    bell.ring();
    bell.ring();
    EXPECT_TRUE(bell.wait(milliseconds(5000)));
    const Clock::time_point start = Clock::now();
    EXPECT_FALSE(bell.wait(milliseconds(30)));
    EXPECT_GE(Clock::now() - start, milliseconds(30));
}

TEST(Doorbell, ARingFromAnotherThreadEndsTheWait) {
    Doorbell bell;
    const Clock::time_point start = Clock::now();
    std::thread ringer([&] {
        std::this_thread::sleep_for(milliseconds(20));
        bell.ring();
    });
    EXPECT_TRUE(bell.wait(milliseconds(10000)));
    EXPECT_LT(Clock::now() - start, milliseconds(5000));
    ringer.join();
}

}  // namespace
}  // namespace trajswarm::dds
