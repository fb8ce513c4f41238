#include "polibot/core/lcm_sinks.hpp"

#include <stdexcept>

namespace polibot::core {

void LcmSink::publish_raw(const char* channel, const uint8_t* data, int size, int64_t /*utime*/) {
  // C API: lcm::LCM::publish takes a std::string, which allocates for channel names longer than
  // the small-string buffer (15 chars, e.g. POLIBOT_SUSPENSION) on every publish.
  if (lcm_publish(lcm_.getUnderlyingLCM(), channel, data, static_cast<unsigned int>(size)) != 0)
    ++failures_;
}

LcmLogSink::LcmLogSink(const std::string& path) : log_(new lcm::LogFile(path, "w")) {
  if (!log_->good()) {
    delete log_;
    throw std::runtime_error("cannot open LCM log for writing: " + path);
  }
}

LcmLogSink::~LcmLogSink() { delete log_; }

void LcmLogSink::publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) {
  lcm::LogEvent ev;
  ev.eventnum = events_;
  ev.timestamp = utime;
  ev.channel = channel;
  ev.datalen = size;
  ev.data = const_cast<uint8_t*>(data);
  log_->writeEvent(&ev);
  ++events_;
}

void RecordingSink::publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) {
  if (messages_.size() >= max_messages_) {
    ++dropped_;
    return;
  }
  messages_.push_back(Message{channel, std::vector<uint8_t>(data, data + size), utime});
}

}  // namespace polibot::core
