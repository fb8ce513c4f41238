#pragma once
// The seam between algorithms and I/O. Every onboard process is a Node: it receives CAN frames and
// LCM messages, is stepped periodically on the clock it is given, and writes its outputs to sinks.
// The same Node object runs live (polibot-<process>: LCM over UDP multicast, a CAN transport, the
// system or simulation clock) and in deterministic replay (polibot-replay: frames and messages from
// logs, log time, outputs to an LCM log). Nodes never read a clock, open sockets or touch LCM.
#include <cstdint>
#include <string>
#include <vector>

#include "polibot/can/can_frame.hpp"

namespace polibot::core {

// Where a node's LCM messages go (live LCM or an LCM log file). publish() encodes into a buffer
// owned by the sink (allocated at init), so publishing does not allocate.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  // data/size: an LCM-encoded message; utime: the message time (us, node clock).
  virtual void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) = 0;

  // Encodes an lcm-gen message type and publishes it. Returns false (and counts) when the
  // message does not fit the sink buffer.
  template <class Message>
  bool publish(const char* channel, const Message& msg) {
    const int size = msg.getEncodedSize();
    if (size > static_cast<int>(kBufferBytes)) {
      ++oversize_drops_;
      return false;
    }
    if (msg.encode(buffer_, 0, size) != size) {
      ++oversize_drops_;
      return false;
    }
    publish_raw(channel, buffer_, size, msg.utime);
    return true;
  }
  int64_t oversize_drops() const { return oversize_drops_; }

 private:
  static constexpr size_t kBufferBytes = 256 * 1024;
  alignas(8) uint8_t buffer_[kBufferBytes];
  int64_t oversize_drops_ = 0;
};

// Where a node's CAN frames go (a CAN transport live, a candump log in replay).
class CanSink {
 public:
  virtual ~CanSink() = default;
  // Returns false when the frame could not be queued (counted by the transport).
  virtual bool send(const can::CanFrame& frame) = 0;
};

struct NodeOutputs {
  MessageSink& lcm;
  CanSink& can;
};

// A named counter a node reports on the health channel (e.g. "can_rx_bad_checksum").
struct Counter {
  const char* name;  // static string
  int64_t value;
};

class Node {
 public:
  virtual ~Node() = default;
  virtual const char* name() const = 0;
  // Period of step(), us.
  virtual int64_t period_us() const = 0;
  // LCM channels to subscribe to; called once at init.
  virtual std::vector<std::string> lcm_channels() const { return {}; }
  // LCM channels step() publishes (the runner's POLIBOT_HEALTH aside); called once at init. The
  // declaration replay routes by (tools/replay: a publish on an undeclared channel is an error).
  virtual std::vector<std::string> published_channels() const { return {}; }
  // True when the node reads the CAN bus.
  virtual bool wants_can() const { return false; }
  // A received CAN frame; frame.timestamp_us is on the node's clock. Must not allocate.
  virtual void on_can(const can::CanFrame& /*frame*/) {}
  // A received LCM message (raw encoded bytes); utime is the receive time on the node's clock.
  // Must not allocate (decode into preallocated members).
  virtual void on_lcm(const char* /*channel*/, const uint8_t* /*data*/, int /*size*/,
                      int64_t /*utime*/) {}
  // The periodic step at time now_us (node clock). Must not allocate.
  virtual void step(int64_t now_us, NodeOutputs& out) = 0;
  // Writes up to max counters into out and returns how many were written.
  virtual int counters(Counter* /*out*/, int /*max*/) const { return 0; }
  // Why the node cannot make progress right now (e.g. "NO_PATH: start is off the map"), or
  // nullptr when it can. The runner reports it on the health channel (state DEGRADED, detail).
  // The string must stay valid until the next call; must not allocate.
  virtual const char* health_problem() const { return nullptr; }
};

}  // namespace polibot::core
