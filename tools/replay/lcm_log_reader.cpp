#include "lcm_log_reader.hpp"

#include <stdexcept>

namespace polibot::replay {
namespace {
constexpr uint32_t kSync = 0xEDA1DA01u;
constexpr size_t kHeaderBytes = 8 + 8 + 4 + 4;

uint64_t be64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}
uint32_t be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
}  // namespace

LcmLogReader::LcmLogReader(const std::string& path, LcmLogLimits limits) : limits_(limits) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw std::runtime_error("cannot read LCM log " + path);
  check_start(path);
}

LcmLogReader::LcmLogReader(const uint8_t* data, size_t size, const std::string& name,
                           LcmLogLimits limits)
    : limits_(limits) {
  // fmemopen needs a non-empty buffer; an empty input is rejected below anyway.
  static const uint8_t kEmpty[1] = {0};
  file_ = fmemopen(const_cast<uint8_t*>(size ? data : kEmpty), size ? size : 1, "rb");
  if (!file_) throw std::runtime_error("cannot read LCM log " + name);
  if (!size) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error("LCM log " + name + " is empty");
  }
  check_start(name);
}

LcmLogReader::~LcmLogReader() {
  if (file_) std::fclose(file_);
}

void LcmLogReader::check_start(const std::string& name) {
  uint8_t b[4];
  const size_t n = std::fread(b, 1, 4, file_);
  const char* why = n == 0                        ? "is empty"
                    : (n < 4 || be32(b) != kSync) ? "is not an LCM log (no "
                                                    "sync word at the start)"
                                                  : nullptr;
  if (why) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error("LCM log " + name + " " + why);
  }
  at_sync_ = true;
}

bool LcmLogReader::read_exact(void* dst, size_t n) {
  return n == 0 || std::fread(dst, 1, n, file_) == n;
}

bool LcmLogReader::find_sync() {
  // Slide a 4-byte window over the stream until it holds the sync word.
  uint32_t window = 0;
  int have = 0;
  int64_t skipped = 0;
  ++damage_.damaged_regions;
  int c;
  while ((c = std::fgetc(file_)) != EOF) {
    window = (window << 8) | static_cast<uint8_t>(c);
    if (++have >= 4 && window == kSync) {
      damage_.bytes_skipped += skipped;
      return true;
    }
    if (have >= 4) ++skipped;
  }
  damage_.bytes_skipped += skipped + (have < 4 ? have : 3);
  return false;
}

bool LcmLogReader::next(LcmLogRecord& out) {
  if (!file_) return false;
  while (true) {
    if (!at_sync_) {
      uint8_t b[4];
      const size_t n = std::fread(b, 1, 4, file_);
      if (n == 0) return false;  // clean end
      if (n < 4) {
        damage_.truncated_tail = true;
        return false;
      }
      if (be32(b) != kSync) {
        // Put the 3 bytes after the first back in play: the sync word may start inside them.
        if (std::fseek(file_, -3, SEEK_CUR) != 0 || !find_sync()) return false;
      }
    }
    at_sync_ = false;
    const long header_pos = std::ftell(file_);
    uint8_t h[kHeaderBytes];
    if (!read_exact(h, sizeof h)) {
      damage_.truncated_tail = true;
      return false;
    }
    const int64_t num = static_cast<int64_t>(be64(h));
    const int64_t ts = static_cast<int64_t>(be64(h + 8));
    const int32_t chan_len = static_cast<int32_t>(be32(h + 16));
    const int32_t data_len = static_cast<int32_t>(be32(h + 20));
    bool ok = chan_len > 0 && chan_len <= limits_.max_channel_bytes && data_len >= 0 &&
              data_len <= limits_.max_data_bytes;
    if (ok) {
      out.channel.resize(static_cast<size_t>(chan_len));
      if (!read_exact(&out.channel[0], out.channel.size())) {
        damage_.truncated_tail = true;
        return false;
      }
      for (char ch : out.channel) ok = ok && ch > ' ' && ch < 127;  // printable, no NUL/space
    }
    if (ok) {
      out.data.resize(static_cast<size_t>(data_len));
      if (!read_exact(out.data.data(), out.data.size())) {
        damage_.truncated_tail = true;
        return false;
      }
      out.event_number = num;
      out.timestamp_us = ts;
      ++events_;
      return true;
    }
    // A damaged header: search for the next sync word from just after this one.
    ++damage_.bad_headers;
    if (header_pos < 0 || std::fseek(file_, header_pos, SEEK_SET) != 0 || !find_sync())
      return false;
    at_sync_ = true;
  }
}

}  // namespace polibot::replay
