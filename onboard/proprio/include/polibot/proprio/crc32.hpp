#pragma once
// CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) for model-file checksums. Written by hand because
// none of the project's libraries exposes a plain checksum; 256-entry table built once at compile
// time.
#include <array>
#include <cstddef>
#include <cstdint>

namespace polibot::proprio {

class Crc32 {
 public:
  void update(const void* data, std::size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (std::size_t i = 0; i < n; ++i) crc_ = table()[(crc_ ^ p[i]) & 0xFFu] ^ (crc_ >> 8);
  }
  uint32_t value() const { return crc_ ^ 0xFFFFFFFFu; }
  static uint32_t of(const void* data, std::size_t n) {
    Crc32 c;
    c.update(data, n);
    return c.value();
  }

 private:
  static const std::array<uint32_t, 256>& table() {
    static const std::array<uint32_t, 256> t = [] {
      std::array<uint32_t, 256> a{};
      for (uint32_t i = 0; i < 256; ++i) {
        uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        a[i] = c;
      }
      return a;
    }();
    return t;
  }
  uint32_t crc_ = 0xFFFFFFFFu;
};

}  // namespace polibot::proprio
