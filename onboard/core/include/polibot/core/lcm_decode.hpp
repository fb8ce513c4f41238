#pragma once
// Decoding an untrusted LCM message. The C++ code lcm-gen 1.4 generates for `string` fields does
// `assign(p, len - 1)` after checking only len <= remaining bytes: a length field of 0 or a
// negative one makes it throw std::length_error out of decode() (found by
// tests/fuzz/fuzz_lcm_messages), which would end the process from inside on_lcm. decode_lcm() turns
// that into the usual -1. Use it for every message type with a string field; it allocates nothing
// on valid input.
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

}  // namespace polibot::core
