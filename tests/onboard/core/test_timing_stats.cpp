#include <gtest/gtest.h>

#include "polibot/core/timing_stats.hpp"

TEST(TimingStats, PercentilesBracketTheSamples) {
  polibot::core::TimingStats s;
  for (int i = 1; i <= 100; ++i) s.add(i * 10);  // 10..1000 us
  EXPECT_EQ(s.count(), 100);
  EXPECT_EQ(s.max_us(), 1000);
  const auto p50 = s.percentile(50);
  EXPECT_GE(p50, 500);
  EXPECT_LE(p50, 500 * 1.13);  // histogram resolution: 20 buckets per decade (12 %)
  const auto p99 = s.percentile(99);
  EXPECT_GE(p99, 990);
  EXPECT_LE(p99, 1000);
}

TEST(TimingStats, ResetEmpties) {
  polibot::core::TimingStats s;
  s.add(5);
  s.reset();
  EXPECT_EQ(s.count(), 0);
  EXPECT_EQ(s.percentile(50), 0);
}
