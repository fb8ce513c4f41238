#pragma once
// MessageSink implementations: live LCM, an LCM log file (replay), and an in-memory recorder for
// tests (bounded: at most max_messages kept).
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "polibot/core/node.hpp"

namespace polibot::core {

class LcmSink final : public MessageSink {
 public:
  explicit LcmSink(lcm::LCM& lcm) : lcm_(lcm) {}
  void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override;
  int64_t failures() const { return failures_; }

 private:
  lcm::LCM& lcm_;
  int64_t failures_ = 0;
};

// Writes every message as an event of an LCM log file with its utime as the event timestamp.
class LcmLogSink final : public MessageSink {
 public:
  explicit LcmLogSink(const std::string& path);  // throws std::runtime_error if it cannot open
  ~LcmLogSink() override;
  void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override;
  int64_t events() const { return events_; }

 private:
  lcm::LogFile* log_;
  int64_t events_ = 0;
};

// Keeps published messages in memory (tests). Allocates: not for real-time use.
class RecordingSink final : public MessageSink {
 public:
  struct Message {
    std::string channel;
    std::vector<uint8_t> data;
    int64_t utime;
  };
  explicit RecordingSink(size_t max_messages = 100000) : max_messages_(max_messages) {}
  void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override;
  const std::vector<Message>& messages() const { return messages_; }
  // Decodes every message of a channel as type M.
  template <class M>
  std::vector<M> decode_all(const std::string& channel) const {
    std::vector<M> out;
    for (const auto& m : messages_) {
      if (m.channel != channel) continue;
      M msg;
      if (msg.decode(m.data.data(), 0, static_cast<int>(m.data.size())) > 0) out.push_back(msg);
    }
    return out;
  }
  void clear() { messages_.clear(); }
  int64_t dropped() const { return dropped_; }

 private:
  size_t max_messages_;
  std::vector<Message> messages_;
  int64_t dropped_ = 0;
};

// A CanSink that keeps frames in memory (tests) up to a bound.
class RecordingCanSink final : public CanSink {
 public:
  explicit RecordingCanSink(size_t max_frames = 100000) : max_frames_(max_frames) {}
  bool send(const can::CanFrame& frame) override {
    if (frames_.size() >= max_frames_) return false;
    frames_.push_back(frame);
    return true;
  }
  std::vector<can::CanFrame> frames_;

 private:
  size_t max_frames_;
};

}  // namespace polibot::core
