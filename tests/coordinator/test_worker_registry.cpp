// Worker liveness from heartbeats: join, timeout, "stopping", capacity.
#include <gtest/gtest.h>

#include "coordinator/worker_registry.hpp"
#include "trajswarm/core/error.hpp"

using namespace trajswarm::coordinator;

TEST(WorkerRegistry, HeartbeatsTimeoutsAndStopping) {
    WorkerRegistry registry(2.0, 2);
    EXPECT_TRUE(registry.heartbeat("b", 4, "idle", 1, 0.0, 0.0));
    EXPECT_TRUE(registry.heartbeat("a", 0, "idle", 1, 0.0, 0.5));  // 0 threads counts as 1
    EXPECT_FALSE(registry.heartbeat("b", 4, "evaluating", 2, 900.0, 1.5));
    EXPECT_EQ(registry.live(), (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(registry.capacity("a"), 2u);
    EXPECT_EQ(registry.capacity("b"), 8u);
    EXPECT_EQ(registry.capacity("nobody"), 0u);
    EXPECT_EQ(registry.total_threads(), 5u);
    EXPECT_EQ(registry.joined_at("b"), 0.0);  // the first heartbeat, not the latest
    EXPECT_EQ(registry.joined_at("a"), 0.5);

    EXPECT_TRUE(registry.expire(2.5).empty());  // a: 2.0 s silent, not more
    EXPECT_EQ(registry.expire(2.6), (std::vector<std::string>{"a"}));
    EXPECT_FALSE(registry.alive("a"));
    EXPECT_TRUE(registry.alive("b"));

    // A stopping worker leaves at once and is reported once.
    EXPECT_FALSE(registry.heartbeat("b", 4, "stopping", 3, 0.0, 2.7));
    EXPECT_FALSE(registry.alive("b"));
    EXPECT_EQ(registry.expire(2.7), (std::vector<std::string>{"b"}));
    EXPECT_TRUE(registry.expire(2.8).empty());
    EXPECT_EQ(registry.size(), 0u);
    // It may come back.
    EXPECT_TRUE(registry.heartbeat("b", 1, "idle", 1, 0.0, 3.0));
    EXPECT_EQ(registry.total_threads(), 1u);

    EXPECT_THROW(WorkerRegistry(0.0, 2), trajswarm::Error);
    EXPECT_THROW(WorkerRegistry(1.0, 0), trajswarm::Error);
}

TEST(WorkerRegistry, UnresponsiveWorkersGetOnlyPeriodicProbes) {
    WorkerRegistry registry(2.0, 2);
    registry.heartbeat("w1", 1, "idle", 1, 0.0, 0.0);
    EXPECT_FALSE(registry.unresponsive("w1"));
    EXPECT_FALSE(registry.take_probe("w1", 0.0, 2.0));  // responsive: no probes
    EXPECT_TRUE(registry.mark_unresponsive("w1"));
    EXPECT_FALSE(registry.mark_unresponsive("w1"));  // already
    EXPECT_TRUE(registry.unresponsive("w1"));
    EXPECT_TRUE(registry.take_probe("w1", 10.0, 2.0));
    EXPECT_FALSE(registry.take_probe("w1", 11.0, 2.0));  // too soon
    EXPECT_TRUE(registry.take_probe("w1", 12.5, 2.0));
    EXPECT_TRUE(registry.mark_responsive("w1"));
    EXPECT_FALSE(registry.mark_responsive("w1"));
    EXPECT_FALSE(registry.unresponsive("w1"));
    EXPECT_FALSE(registry.mark_unresponsive("unknown"));
    EXPECT_FALSE(registry.unresponsive("unknown"));
}
