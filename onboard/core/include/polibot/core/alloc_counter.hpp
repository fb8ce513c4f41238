#pragma once
// Counts heap allocations made by the calling thread (global operator new / malloc-through-new is
// replaced in alloc_counter.cpp, which every binary linking polibot_core gets). Used by tests to
// prove a steady-state step allocates nothing, and by the node runner to report it on health.
//
//   polibot::core::AllocationScope scope;
//   node.step(now, outputs);
//   EXPECT_EQ(scope.allocations(), 0);
#include <cstdint>

namespace polibot::core {

struct AllocationCounter {
  // Allocations (operator new calls) made by this thread since it started.
  static uint64_t thread_allocations();
};

class AllocationScope {
 public:
  AllocationScope() : start_(AllocationCounter::thread_allocations()) {}
  uint64_t allocations() const { return AllocationCounter::thread_allocations() - start_; }

 private:
  uint64_t start_;
};

}  // namespace polibot::core
