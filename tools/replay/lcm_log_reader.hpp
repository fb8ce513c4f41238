#pragma once
// A defensive reader of LCM log files (the liblcm event-log format: per event a sync word
// 0xEDA1DA01, event number i64, timestamp i64 (us), channel length i32, data length i32, all
// big-endian, then the channel name and the data). liblcm's own reader trusts the lengths (a data
// length of 0x7FFFFFFF makes it allocate 2 GB and crash) and stops silently at the first damage;
// this one bounds every length, resynchronises on the next sync word after damage, and counts
// what it skipped, so a damaged log is replayed as far as it can be and the damage is reported.
//
// Contract: next() never throws, never reads more than the limits allow into memory, and returns
// every intact event in file order. A file that does not start with the sync word (a text file,
// an empty file) is rejected by the constructor (std::runtime_error naming the file).
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace polibot::replay {

struct LcmLogLimits {
  int32_t max_channel_bytes = 256;            // LCM itself allows 255
  int32_t max_data_bytes = 16 * 1024 * 1024;  // largest message the stack writes is ~100 kB
};

struct LcmLogRecord {
  int64_t event_number = 0;
  int64_t timestamp_us = 0;
  std::string channel;
  std::vector<uint8_t> data;  // capacity grows to the largest event read (bounded by the limits)
};

struct LcmLogDamage {
  int64_t damaged_regions = 0;  // places where the reader had to search for the next sync word
  int64_t bytes_skipped = 0;    // bytes thrown away while searching
  int64_t bad_headers = 0;      // headers with a length or channel name outside the limits
  bool truncated_tail = false;  // the file ends inside an event
  bool any() const { return damaged_regions > 0 || bad_headers > 0 || truncated_tail; }
};

class LcmLogReader {
 public:
  // Opens a log file. Throws std::runtime_error when it cannot be opened, is empty or does not
  // start with the sync word.
  explicit LcmLogReader(const std::string& path, LcmLogLimits limits = {});
  // Reads from memory (the fuzz target); `name` appears in error messages.
  LcmLogReader(const uint8_t* data, size_t size, const std::string& name, LcmLogLimits limits = {});
  ~LcmLogReader();
  LcmLogReader(const LcmLogReader&) = delete;
  LcmLogReader& operator=(const LcmLogReader&) = delete;

  // The next intact event; false at the end of the file.
  bool next(LcmLogRecord& out);
  const LcmLogDamage& damage() const { return damage_; }
  int64_t events() const { return events_; }

 private:
  void check_start(const std::string& name);
  bool read_exact(void* dst, size_t n);
  bool find_sync();  // positions the stream after the next sync word; false at EOF

  std::FILE* file_ = nullptr;
  LcmLogLimits limits_;
  LcmLogDamage damage_;
  int64_t events_ = 0;
  bool at_sync_ = false;  // the sync word of the next event has already been consumed
};

}  // namespace polibot::replay
