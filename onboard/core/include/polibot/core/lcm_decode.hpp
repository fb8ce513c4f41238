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
// [1, bytes left]. terrain_class_t (POLIBOT_TERRAIN, read by the planner): hash, utime,
// window_start_utime, class_id, class_name, difficulty, reason, reason_detail, then fixed fields.
inline bool terrain_class_strings_ok(const uint8_t* d, int size) {
  int pos = 8 + 8 + 8 + 1;
  auto string_ok = [&]() {
    if (pos < 0 || size - pos < 4) return false;
    const int32_t len =
        static_cast<int32_t>((uint32_t{d[pos]} << 24) | (uint32_t{d[pos + 1]} << 16) |
                             (uint32_t{d[pos + 2]} << 8) | d[pos + 3]);
    pos += 4;
    if (len < 1 || len > size - pos) return false;
    pos += len;
    return true;
  };
  if (!string_ok()) return false;
  pos += 2;
  return string_ok();
}

}  // namespace polibot::core
