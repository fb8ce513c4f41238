// OutputQueue: every frame and message reaches the sinks, in order, with its bytes; a full ring
// waits instead of dropping; a record larger than the ring passes through; no allocation in push.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/core/output_queue.hpp"

namespace polibot::core {
namespace {

// A sink that is slow on purpose (so the ring fills) and records what it got. Called from the
// queue's I/O thread only; read after the queue is destroyed or drained.
struct SlowCanSink final : CanSink {
  std::vector<can::CanFrame> frames;
  int delay_us = 0;
  bool send(const can::CanFrame& f) override {
    if (delay_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    frames.push_back(f);
    return true;
  }
};

can::CanFrame frame(uint32_t i) {
  can::CanFrame f;
  f.id = 0x100 + (i % 0x600);
  f.dlc = 8;
  for (int b = 0; b < 8; ++b) f.data[b] = static_cast<uint8_t>(i >> (b % 4 * 8));
  f.timestamp_us = 1000 * static_cast<int64_t>(i);
  return f;
}

std::vector<uint8_t> payload(uint32_t i, size_t size) {
  std::vector<uint8_t> p(size);
  for (size_t k = 0; k < size; ++k) p[k] = static_cast<uint8_t>(i * 31 + k);
  return p;
}

TEST(OutputQueue, InterleavedFramesAndMessagesArriveInOrderWithTheirBytes) {
  SlowCanSink can;
  RecordingSink lcm;
  std::vector<std::vector<uint8_t>> sent;
  {
    OutputQueue q(8192, &can, &lcm);  // small: the 3000 records below wrap it many times
    for (uint32_t i = 0; i < 3000; ++i) {
      q.can_sink().send(frame(i));
      if (i % 3 == 0) {
        sent.push_back(payload(i, 1 + (i * 7919) % 700));  // odd sizes: padding at every offset
        q.message_sink().publish_raw(i % 2 ? "CH_ODD" : "CH_EVEN", sent.back().data(),
                                     static_cast<int>(sent.back().size()), i);
      }
    }
  }  // the destructor drains
  ASSERT_EQ(can.frames.size(), 3000u);
  for (uint32_t i = 0; i < 3000; ++i) {
    const can::CanFrame want = frame(i);
    EXPECT_EQ(can.frames[i].id, want.id);
    EXPECT_EQ(can.frames[i].timestamp_us, want.timestamp_us);
    EXPECT_EQ(0, std::memcmp(can.frames[i].data, want.data, 8));
  }
  ASSERT_EQ(lcm.messages().size(), sent.size());
  for (size_t k = 0; k < sent.size(); ++k) {
    const uint32_t i = static_cast<uint32_t>(3 * k);
    EXPECT_EQ(lcm.messages()[k].channel, i % 2 ? "CH_ODD" : "CH_EVEN");
    EXPECT_EQ(lcm.messages()[k].utime, static_cast<int64_t>(i));
    EXPECT_EQ(lcm.messages()[k].data, sent[k]);
  }
}

TEST(OutputQueue, AFullRingMakesTheProducerWaitAndLosesNothing) {
  SlowCanSink can;
  can.delay_us = 200;  // the I/O thread falls behind at once
  int64_t waits = 0;
  {
    OutputQueue q(4096, &can, nullptr);
    for (uint32_t i = 0; i < 400; ++i) q.can_sink().send(frame(i));
    waits = q.waits();
    EXPECT_LE(q.high_water_bytes(), q.capacity_bytes());
  }
  EXPECT_GT(waits, 0);
  ASSERT_EQ(can.frames.size(), 400u);
  for (uint32_t i = 0; i < 400; ++i) EXPECT_EQ(can.frames[i].timestamp_us, 1000 * int64_t{i});
}

TEST(OutputQueue, ARecordLargerThanTheRingIsPassedThroughInOrder) {
  SlowCanSink can;
  RecordingSink lcm;
  const std::vector<uint8_t> big = payload(7, 100000);  // a full terrain patch is ~100 kB
  {
    OutputQueue q(4096, &can, &lcm);
    q.can_sink().send(frame(1));
    q.message_sink().publish_raw("BIG", big.data(), static_cast<int>(big.size()), 5);
    q.can_sink().send(frame(2));
    EXPECT_EQ(q.passthrough(), 1);
  }
  ASSERT_EQ(can.frames.size(), 2u);
  ASSERT_EQ(lcm.messages().size(), 1u);
  EXPECT_EQ(lcm.messages()[0].data, big);
}

TEST(OutputQueue, DrainReturnsOnceEverythingQueuedHasBeenSent) {
  SlowCanSink can;
  can.delay_us = 100;
  OutputQueue q(1 << 16, &can, nullptr);
  for (uint32_t i = 0; i < 50; ++i) q.can_sink().send(frame(i));
  q.drain();
  EXPECT_EQ(can.frames.size(), 50u);  // read while the queue is idle: nothing else touches it
}

TEST(OutputQueue, QueueingDoesNotAllocate) {
  RecordingSink lcm(10);  // the recorder (I/O thread) allocates; the count is this thread's
  SlowCanSink can;
  can.frames.reserve(1000);
  OutputQueue q(1 << 20, &can, &lcm);
  const std::vector<uint8_t> msg = payload(3, 500);
  const can::CanFrame f = frame(9);
  AllocationScope scope;
  for (int i = 0; i < 1000; ++i) {
    q.message_sink().publish_raw("CH", msg.data(), static_cast<int>(msg.size()), i);
    q.can_sink().send(f);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(OutputQueue, RejectsARingTooSmallToHoldAFrame) {
  EXPECT_THROW(OutputQueue(100, nullptr, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace polibot::core
