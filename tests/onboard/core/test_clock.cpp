#include <gtest/gtest.h>

#include "polibot/core/clock.hpp"

TEST(ManualClock, NeverGoesBackwardsAndCounts) {
  polibot::core::ManualClock c;
  c.set(100);
  c.set(50);
  EXPECT_EQ(c.now_us(), 100);
  EXPECT_EQ(c.backwards_count(), 1);
  EXPECT_TRUE(c.is_external());
}

TEST(SystemClock, MonotonicAdvances) {
  const int64_t a = polibot::core::SystemClock::monotonic_us();
  const int64_t b = polibot::core::SystemClock::monotonic_us();
  EXPECT_GE(b, a);
  polibot::core::SystemClock sc;
  EXPECT_GT(sc.now_us(), 1600000000LL * 1000000);  // after 2020
}
