#pragma once
// OutputQueue: takes a real-time loop's outgoing CAN frames and LCM messages off its thread.
//
// The producer (the loop) copies each frame / encoded message into a fixed byte ring allocated at
// construction; one I/O thread drains the ring in order into the real sinks (CAN transport +
// candump, live LCM + log file). A send syscall on a loaded host costs 10-30 us, and a simulator
// step that emits 7 CAN frames and 2-3 LCM messages at once overran its 125 us budget (1 ms step at
// 8x) on every sensor step; queued, the step only copies bytes.
//
// Contract:
//  - single producer: can_sink() / message_sink() / wake() / drain() are called from one thread;
//  - latency: records wait for the producer's wake() (call it where the loop is about to sleep),
//    or at most 2 ms (the I/O thread's poll);
//  - order: frames and messages reach the sinks in the order they were queued;
//  - nothing is lost: a full ring makes the producer wait for space (counted in waits()); a record
//    larger than the whole ring is passed through synchronously after the ring drains (counted in
//    passthrough());
//  - no allocation after construction (the sinks themselves must not allocate either);
//  - drain() returns once everything queued so far has reached the sinks; the destructor drains
//    and joins the thread.
// Errors: the constructor throws std::invalid_argument for a ring under 4 KiB.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "polibot/core/node.hpp"

namespace polibot::core {

class OutputQueue {
 public:
  // can / lcm: the real sinks (either may be null: records for it are dropped at the producer).
  OutputQueue(size_t capacity_bytes, CanSink* can, MessageSink* lcm);
  ~OutputQueue();
  OutputQueue(const OutputQueue&) = delete;
  OutputQueue& operator=(const OutputQueue&) = delete;

  CanSink& can_sink() { return can_front_; }
  MessageSink& message_sink() { return lcm_front_; }
  // Wakes the I/O thread if it sleeps. Call it where the loop is about to sleep (a wake-up in the
  // middle of a step lets the I/O thread preempt the step on a busy core).
  void wake();
  // Blocks until every record queued so far has been handed to the sinks.
  void drain();

  int64_t waits() const { return waits_.load(std::memory_order_relaxed); }
  int64_t passthrough() const { return passthrough_; }
  int64_t records() const { return records_; }
  // Largest ring occupancy seen by the producer, bytes.
  size_t high_water_bytes() const { return high_water_; }
  size_t capacity_bytes() const { return ring_.size(); }

 private:
  struct CanFront final : CanSink {
    OutputQueue* q = nullptr;
    bool send(const can::CanFrame& frame) override;
  };
  struct LcmFront final : MessageSink {
    OutputQueue* q = nullptr;
    void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override;
  };

  // Record layout in the ring (8-byte aligned): u32 total bytes | u32 payload bytes | u8 kind |
  // u8 channel length | 6 bytes 0 | i64 utime | channel + NUL (padded to 8) | payload (padded to
  // 8). kind kSkip pads the rest of the ring so that no record wraps.
  enum Kind : uint8_t { kSkip = 0, kCan = 1, kLcm = 2 };
  static constexpr size_t kHeader = 24;

  void push(Kind kind, const char* channel, size_t channel_len, const uint8_t* data, size_t size,
            int64_t utime);
  uint8_t* reserve(size_t total);
  void run();
  uint64_t consume_one(uint64_t tail);
  void wait_for_space(size_t total);

  std::vector<uint8_t> ring_;
  CanSink* can_;
  MessageSink* lcm_;
  CanFront can_front_;
  LcmFront lcm_front_;
  // head_: producer's write offset (monotonic byte count); tail_: consumer's read offset.
  std::atomic<uint64_t> head_{0};
  std::atomic<uint64_t> tail_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> sleeping_{false};
  std::atomic<int64_t> waits_{0};
  int64_t passthrough_ = 0;
  int64_t records_ = 0;
  size_t high_water_ = 0;
  std::mutex mu_;
  std::condition_variable work_cv_;   // I/O thread waits for records
  std::condition_variable space_cv_;  // producer waits for space / drain
  std::thread thread_;
};

}  // namespace polibot::core
