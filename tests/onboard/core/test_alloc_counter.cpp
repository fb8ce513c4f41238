#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

#include "polibot/core/alloc_counter.hpp"

using polibot::core::AllocationScope;

TEST(AllocationCounter, CountsNew) {
  AllocationScope scope;
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(scope.allocations(), 1u);
}

TEST(AllocationCounter, CountsVectorGrowth) {
  AllocationScope scope;
  std::vector<int> v;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  EXPECT_GE(scope.allocations(), 2u);
}

TEST(AllocationCounter, StackWorkIsZero) {
  AllocationScope scope;
  volatile double acc = 0;
  double buf[64];
  for (int i = 0; i < 64; ++i) buf[i] = i * 0.5;
  for (double b : buf) acc = acc + b;
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(AllocationCounter, OtherThreadsDoNotCount) {
  AllocationScope scope;
  uint64_t other = 0;
  std::thread t([&] {
    AllocationScope inner;
    std::vector<int> v(1000);
    other = inner.allocations();
  });
  const uint64_t after_spawn = scope.allocations();  // std::thread itself allocates its state
  t.join();
  EXPECT_EQ(other, 1u);
  EXPECT_EQ(scope.allocations(), after_spawn);
}
