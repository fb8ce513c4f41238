#include <gtest/gtest.h>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/core/ring_buffer.hpp"

using polibot::core::FixedVector;
using polibot::core::RingBuffer;

TEST(RingBuffer, KeepsInsertionOrder) {
  RingBuffer<int> rb(4);
  for (int i = 0; i < 3; ++i) rb.push(i);
  ASSERT_EQ(rb.size(), 3u);
  EXPECT_EQ(rb.oldest(), 0);
  EXPECT_EQ(rb.newest(), 2);
  EXPECT_EQ(rb[1], 1);
}

TEST(RingBuffer, PushOverwritesOldestWhenFullAndReportsIt) {
  RingBuffer<int> rb(3);
  EXPECT_FALSE(rb.push(1));
  EXPECT_FALSE(rb.push(2));
  EXPECT_FALSE(rb.push(3));
  EXPECT_TRUE(rb.push(4));
  EXPECT_EQ(rb.size(), 3u);
  EXPECT_EQ(rb.oldest(), 2);
  EXPECT_EQ(rb.newest(), 4);
}

TEST(RingBuffer, TryPushRefusesWhenFull) {
  RingBuffer<int> rb(2);
  EXPECT_TRUE(rb.try_push(1));
  EXPECT_TRUE(rb.try_push(2));
  EXPECT_FALSE(rb.try_push(3));
  int v = 0;
  EXPECT_TRUE(rb.pop(v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(rb.try_push(3));
  EXPECT_EQ(rb.newest(), 3);
}

TEST(RingBuffer, PopOnEmptyFails) {
  RingBuffer<double> rb(1);
  double v = 7.0;
  EXPECT_FALSE(rb.pop(v));
  EXPECT_EQ(v, 7.0);
}

TEST(RingBuffer, ZeroCapacityIsAnError) { EXPECT_THROW(RingBuffer<int>(0), std::invalid_argument); }

TEST(RingBuffer, SteadyStatePushPopDoesNotAllocate) {
  RingBuffer<int> rb(16);
  polibot::core::AllocationScope scope;
  int out = 0;
  for (int i = 0; i < 1000; ++i) {
    rb.push(i);
    if (i % 3 == 0) rb.pop(out);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(FixedVector, RefusesBeyondCapacity) {
  FixedVector<int> v(2);
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_FALSE(v.push_back(3));
  EXPECT_EQ(v.size(), 2u);
  int sum = 0;
  for (int x : v) sum += x;
  EXPECT_EQ(sum, 3);
}
