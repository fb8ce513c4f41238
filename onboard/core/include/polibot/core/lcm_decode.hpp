#pragma once
// Decoding an untrusted LCM message. The C++ code lcm-gen 1.4 generates for `string` fields does
// `assign(p, len - 1)` after checking only len <= remaining bytes: a length field of 0 or a
// negative one makes it throw std::length_error out of decode() (found by
// tests/fuzz/fuzz_lcm_messages), which would end the process from inside on_lcm. decode_lcm() turns
// that into the usual -1. Use it for every message type with a string field; it allocates nothing
// on valid input.
#include <cstdint>
#include <exception>

namespace polibot::core {

// Returns the number of bytes decoded, or < 0 when the bytes are not a valid `Message`.
template <class Message>
int decode_lcm(Message& msg, const void* data, int size) noexcept {
  try {
    return msg.decode(data, 0, size);
  } catch (const std::exception&) {
    return -1;
  }
}

// The same code computes `len - 1` on the int32 length read from the message: INT32_MIN overflows
// (undefined behaviour; in practice a 2 GB copy beyond the buffer). decode_lcm cannot catch that,
// so types with strings that a process reads are pre-checked: every string length must be in
// [1, bytes left] (the *_strings_ok functions below, one per type, walking its layout).
// A walk over an encoded message's layout that checks every string length before decode() does:
// skip(n) passes n fixed bytes, string() one string (length in [1, bytes left]), i32() reads a
// count. Starts after the 8-byte type hash. No allocation.
class LcmLayoutCheck {
 public:
  LcmLayoutCheck(const uint8_t* d, int size) : d_(d), size_(size) {}
  LcmLayoutCheck& skip(int n) {
    if (ok_ && (n < 0 || size_ - pos_ < n)) ok_ = false;
    if (ok_) pos_ += n;
    return *this;
  }
  int32_t i32() {
    if (!ok_ || size_ - pos_ < 4) {
      ok_ = false;
      return 0;
    }
    const int32_t v =
        static_cast<int32_t>((uint32_t{d_[pos_]} << 24) | (uint32_t{d_[pos_ + 1]} << 16) |
                             (uint32_t{d_[pos_ + 2]} << 8) | d_[pos_ + 3]);
    pos_ += 4;
    return v;
  }
  LcmLayoutCheck& string() {
    const int32_t len = i32();
    if (ok_ && (len < 1 || len > size_ - pos_)) ok_ = false;
    if (ok_) pos_ += len;
    return *this;
  }
  bool ok() const { return ok_; }

 private:
  const uint8_t* d_;
  int size_;
  int pos_ = 8;
  bool ok_ = true;
};

// health_t: utime, process, pid, state, detail, 60 bytes of figures, n_counters, counter_names[].
inline bool health_strings_ok(const uint8_t* d, int size) {
  LcmLayoutCheck c(d, size);
  c.skip(8).string().skip(4 + 1).string().skip(60);
  const int32_t n = c.i32();
  if (n < 0 || n > size) return false;
  for (int32_t i = 0; i < n && c.ok(); ++i) c.string();
  return c.ok();
}
// planner_status_t: utime, state, reason, reason_detail, then fixed fields.
inline bool planner_status_strings_ok(const uint8_t* d, int size) {
  return LcmLayoutCheck(d, size).skip(8 + 1 + 1).string().ok();
}
// suspension_state_t (status_detail) and odometry_state_t (detail): utime, status, one string,
// then fixed fields.
inline bool status_detail_strings_ok(const uint8_t* d, int size) {
  return LcmLayoutCheck(d, size).skip(8 + 1).string().ok();
}

inline bool terrain_class_strings_ok(const uint8_t* d, int size) {
  // ... reason_detail, then confidence, n_classes, votes[8], n_pairs, decision_values[28],
  // n_features, features[80], n_samples, filtered_class_id, filtered_class_name (the third string
  // was not checked before: a length of INT32_MIN there reached decode()).
  return LcmLayoutCheck(d, size)
      .skip(8 + 8 + 1)
      .string()
      .skip(1 + 1)
      .string()
      .skip(8 + 1 + 16 + 1 + 224 + 2 + 640 + 4 + 1)
      .string()
      .ok();
}

}  // namespace polibot::core
