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

using polibot::core::TimeGate;

TEST(TimeGate, RejectsAJumpAndKeepsTheTimeBase) {
  TimeGate g(5000000, 10);
  EXPECT_EQ(g.check(1000000), TimeGate::Verdict::kAccepted);
  EXPECT_EQ(g.check(1010000), TimeGate::Verdict::kAccepted);
  EXPECT_EQ(g.check(10000000000000LL), TimeGate::Verdict::kJump);  // +1e13 us
  EXPECT_EQ(g.check(1020000), TimeGate::Verdict::kAccepted);
  EXPECT_EQ(g.last(), 1020000);
  EXPECT_EQ(g.jumps(), 1);
}

TEST(TimeGate, TakesAConsistentNewBaseAfterTenSamples) {
  TimeGate g(5000000, 10);
  g.check(100000000);
  for (int i = 0; i < 9; ++i)
    EXPECT_EQ(g.check(1000 + i * 10000), TimeGate::Verdict::kBackwards) << i;
  EXPECT_EQ(g.check(1000 + 9 * 10000), TimeGate::Verdict::kResync);
  EXPECT_EQ(g.last(), 91000);
  EXPECT_EQ(g.check(101000), TimeGate::Verdict::kAccepted);
}

TEST(TimeGate, ExtremeTimesDoNotOverflow) {
  TimeGate g(5000000, 3);
  g.check(INT64_MIN);
  EXPECT_EQ(g.check(INT64_MAX), TimeGate::Verdict::kJump);
  EXPECT_EQ(g.check(INT64_MIN + 1), TimeGate::Verdict::kAccepted);
}

TEST(ManualClock, IgnoresAFarFutureTime) {
  polibot::core::ManualClock c(5000000);
  c.set(1000000);
  c.set(10000000000000LL);
  c.set(1010000);
  EXPECT_EQ(c.now_us(), 1010000);
  EXPECT_EQ(c.jump_count(), 1);
}
