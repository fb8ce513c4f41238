#include "polibot/core/output_queue.hpp"

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace polibot::core {
namespace {

constexpr size_t align8(size_t n) { return (n + 7) & ~size_t{7}; }

static_assert(std::is_trivially_copyable_v<can::CanFrame>, "frames are queued as bytes");

// The I/O thread re-checks for work at least this often even without a wake-up, so a missed
// notification costs at most this much latency, never a hang.
constexpr auto kPoll = std::chrono::milliseconds(2);

}  // namespace

OutputQueue::OutputQueue(size_t capacity_bytes, CanSink* can, MessageSink* lcm)
    : ring_(align8(capacity_bytes)), can_(can), lcm_(lcm) {
  if (capacity_bytes < 4096)
    throw std::invalid_argument("OutputQueue: capacity must be at least 4096 bytes");
  can_front_.q = this;
  lcm_front_.q = this;
  thread_ = std::thread([this] { run(); });
}

OutputQueue::~OutputQueue() {
  drain();
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_.store(true);
  }
  work_cv_.notify_one();
  thread_.join();
}

bool OutputQueue::CanFront::send(const can::CanFrame& frame) {
  if (!q->can_) return false;
  q->push(kCan, "", 0, reinterpret_cast<const uint8_t*>(&frame), sizeof frame, frame.timestamp_us);
  return true;
}

void OutputQueue::LcmFront::publish_raw(const char* channel, const uint8_t* data, int size,
                                        int64_t utime) {
  if (!q->lcm_ || size < 0) return;
  const size_t len = std::strlen(channel);
  if (len > 255) return;  // LCM channel names are at most 63 characters; never reached
  q->push(kLcm, channel, len, data, static_cast<size_t>(size), utime);
}

void OutputQueue::push(Kind kind, const char* channel, size_t channel_len, const uint8_t* data,
                       size_t size, int64_t utime) {
  const size_t total = kHeader + align8(channel_len + 1) + align8(size);
  ++records_;
  if (total > ring_.size()) {  // larger than the whole ring: hand it over ourselves
    drain();                   // the I/O thread is idle from here until we queue again
    ++passthrough_;
    if (kind == kCan) {
      can::CanFrame f;
      std::memcpy(&f, data, sizeof f);
      can_->send(f);
    } else {
      lcm_->publish_raw(channel, data, static_cast<int>(size), utime);
    }
    return;
  }
  uint8_t* p = reserve(total);
  const uint32_t t32 = static_cast<uint32_t>(total), s32 = static_cast<uint32_t>(size);
  std::memcpy(p, &t32, 4);
  std::memcpy(p + 4, &s32, 4);
  p[8] = kind;
  p[9] = static_cast<uint8_t>(channel_len);
  std::memcpy(p + 16, &utime, 8);
  std::memcpy(p + kHeader, channel, channel_len);
  p[kHeader + channel_len] = 0;
  std::memcpy(p + kHeader + align8(channel_len + 1), data, size);
  head_.store(head_.load(std::memory_order_relaxed) + total, std::memory_order_seq_cst);
  const size_t used = static_cast<size_t>(head_.load(std::memory_order_relaxed) -
                                          tail_.load(std::memory_order_acquire));
  if (used > high_water_) high_water_ = used;
}

// Not called from push(): a woken I/O thread preempts the producer on a busy core (measured: a
// wake per record put the simulator over its step budget on 6 % of the steps instead of 0.5 %).
// The producer wakes it where it is about to sleep anyway. seq_cst store of head_ (push) and load
// of sleeping_ here: either the I/O thread sees the records before it sleeps, or we see it asleep
// and wake it (Dekker pattern); its poll bounds any miss.
void OutputQueue::wake() {
  if (sleeping_.load(std::memory_order_seq_cst)) {
    std::lock_guard<std::mutex> lk(mu_);
    work_cv_.notify_one();
  }
}

// Room for `total` contiguous bytes at the head; a record never wraps: the rest of the ring is
// padded with a skip record first. Publishes the skip by advancing head_ (never the record).
uint8_t* OutputQueue::reserve(size_t total) {
  const size_t cap = ring_.size();
  uint64_t head = head_.load(std::memory_order_relaxed);
  const size_t to_end = cap - static_cast<size_t>(head % cap);
  if (total > to_end) {
    wait_for_space(to_end);
    if (to_end >= kHeader) {  // shorter tails are skipped without a header (consume_one)
      uint8_t* s = &ring_[head % cap];
      const uint32_t t32 = static_cast<uint32_t>(to_end), zero = 0;
      std::memcpy(s, &t32, 4);
      std::memcpy(s + 4, &zero, 4);
      s[8] = kSkip;
    }
    head += to_end;
    head_.store(head, std::memory_order_seq_cst);
  }
  wait_for_space(total);
  return &ring_[head % cap];
}

void OutputQueue::wait_for_space(size_t total) {
  const auto free_bytes = [&] {
    return ring_.size() - static_cast<size_t>(head_.load(std::memory_order_relaxed) -
                                              tail_.load(std::memory_order_acquire));
  };
  if (free_bytes() >= total) return;
  waits_.fetch_add(1, std::memory_order_relaxed);
  std::unique_lock<std::mutex> lk(mu_);
  while (free_bytes() < total) {
    work_cv_.notify_one();
    space_cv_.wait_for(lk, kPoll);
  }
}

void OutputQueue::drain() {
  const uint64_t target = head_.load(std::memory_order_relaxed);
  std::unique_lock<std::mutex> lk(mu_);
  while (tail_.load(std::memory_order_acquire) < target) {
    work_cv_.notify_one();
    space_cv_.wait_for(lk, kPoll);
  }
}

uint64_t OutputQueue::consume_one(uint64_t tail) {
  const size_t to_end = ring_.size() - static_cast<size_t>(tail % ring_.size());
  if (to_end < kHeader) return tail + to_end;  // too short for a header: an implicit skip
  const uint8_t* p = &ring_[tail % ring_.size()];
  uint32_t total = 0, size = 0;
  std::memcpy(&total, p, 4);
  std::memcpy(&size, p + 4, 4);
  const uint8_t kind = p[8];
  const uint8_t* payload = p + kHeader + align8(size_t{p[9]} + 1);
  if (kind == kCan) {
    can::CanFrame f;
    std::memcpy(&f, payload, sizeof f);
    can_->send(f);
  } else if (kind == kLcm) {
    int64_t utime = 0;
    std::memcpy(&utime, p + 16, 8);
    lcm_->publish_raw(reinterpret_cast<const char*>(p + kHeader), payload, static_cast<int>(size),
                      utime);
  }
  return tail + total;
}

void OutputQueue::run() {
  for (;;) {
    uint64_t tail = tail_.load(std::memory_order_relaxed);
    const uint64_t head = head_.load(std::memory_order_seq_cst);
    if (tail == head) {
      std::unique_lock<std::mutex> lk(mu_);
      space_cv_.notify_all();  // drain() waiters
      if (stop_.load()) return;
      sleeping_.store(true, std::memory_order_seq_cst);
      work_cv_.wait_for(
          lk, kPoll, [&] { return head_.load(std::memory_order_seq_cst) != tail || stop_.load(); });
      sleeping_.store(false, std::memory_order_relaxed);
      continue;
    }
    while (tail != head) {
      tail = consume_one(tail);
      tail_.store(tail, std::memory_order_release);
    }
    space_cv_.notify_all();  // a producer waiting for space
  }
}

}  // namespace polibot::core
